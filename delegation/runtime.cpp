#include "delegation/runtime.h"

#include <cstdio>
#include <utility>

#include "common/error.h"
#include "delegation/operator_agent.h"
#include "delegation/platform_agent.h"
#include "tst/stn.h"

namespace tstsim::delegation::detail {

using wire::Msg;
using wire::Perf;
using namespace wire::qualifier;  // NOLINT(google-build-using-namespace): Msg::sub codes

Runtime::Runtime(des::Simulator& sim_ref, des::Network& net, const Problem& problem,
                 const vehicles::CostModel& cost_model, const AllocationConfig& config,
                 const std::vector<TeamMember>& team, const std::vector<OperatorSpec>& ops,
                 int mission_op)
    : sim(sim_ref), pb(problem), cost(cost_model), cfg(config), net_(net) {
  hop_bound = pb.num_vars() + 2;
  for (int p = 0; p < static_cast<int>(team.size()); ++p)
    platforms.push_back(std::make_unique<PlatformAgent>(*this, p, team[p]));
  for (int o = 0; o < static_cast<int>(ops.size()); ++o) {
    std::vector<int> own;
    for (int p = 0; p < static_cast<int>(team.size()); ++p) {
      const std::string& op =
          team[p].operator_name.empty() ? team[p].model.operator_name : team[p].operator_name;
      if (op == ops[o].name) own.push_back(p);
    }
    operators.push_back(std::make_unique<OperatorAgent>(*this, num_platforms() + o, ops[o], own));
  }
  mission_operator = num_platforms() + mission_op;
  // A new session per run: frames still in flight from an earlier run over these endpoints
  // carry another one. The network's message count grows with every send, so two runs that
  // sent anything get different numbers.
  des::ReliableOptions topt;
  topt.max_tries = cfg.transport_max_tries;
  topt.probe_period = cfg.probe_period;
  topt.probe_category = "delegation";
  transport_ = std::make_unique<des::ReliableTransport>(sim, net_, net_.totals().sent_messages + 1,
                                                        std::move(topt));
  transport_->set_deliver([this](des::EndpointId from, des::EndpointId to, des::Message&& m) {
    agent(agent_of_.at(to)).deliver(agent_of_.at(from), wire::decode(m.payload));
  });
  transport_->set_give_up([this](des::EndpointId local, des::EndpointId peer) {
    agent(agent_of_.at(local)).peer_unreachable(agent_of_.at(peer));
  });
  transport_->set_wire([this](std::uint64_t id, std::string_view tag) {
    if (cfg.record_trace) performative_of[id] = std::string(tag);
  });
  const int total = num_platforms() + static_cast<int>(operators.size());
  endpoint_.resize(total);
  for (int a = 0; a < total; ++a) {
    const std::string& nm = agent(a).name();
    auto existing = net_.find_endpoint(nm);
    des::EndpointId e = existing ? *existing : net_.add_endpoint(nm);
    endpoint_[a] = e;
    agent_of_[e] = a;
    net_.set_receiver(e, [this](const des::Delivery& d) { transport_->on_delivery(d); });
  }
  for (int a = 0; a < total; ++a)
    for (int b = 0; b < total; ++b)
      if (a != b && transport_->framed(endpoint_[a], endpoint_[b])) lossy_ = true;
}

Runtime::~Runtime() {
  for (auto e : endpoint_) net_.set_receiver(e, {});
}

RpcAgent& Runtime::agent(int id) {
  if (id < num_platforms()) return *platforms[id];
  return *operators[id - num_platforms()];
}

const std::string& Runtime::agent_name(int id) { return agent(id).name(); }

std::optional<std::int64_t> Runtime::send(int from, int to, const Msg& m) {
  TSTSIM_DEMAND(from != to);
  if (transport_->shuns(endpoint_[from], endpoint_[to])) return std::nullopt;
  des::Message msg;
  msg.category = std::string(wire::perf_category(m.perf));
  msg.payload = wire::encode(m);
  if (cfg.record_trace) {
    char head[48];
    std::snprintf(head, sizeof head, "[%12.6fs] ", sim.now().to_seconds());
    std::string line = head;
    // A check message's node field is the check it restores (not a node): shown as "-".
    const bool check = m.perf == wire::Perf::kValues || m.perf == wire::Perf::kCheckReset;
    line += agent_name(from) + " -> " + agent_name(to) + " " +
            std::string(wire::perf_name(m.perf)) + " " + msg.category + " " +
            std::to_string(msg.payload.size()) + "B " +
            (!check && m.node >= 0 && m.node < pb.n ? pb.name[m.node] : std::string("-"));
    trace.push_back(std::move(line));
  }
  // On links that may lose, duplicate or reorder, the transport numbers the message, re-sends
  // it until acknowledged and delivers it once, in order (retransmissions and acknowledgements
  // count in the statistics of its category); on perfect links it goes out as is.
  const bool framed = transport_->framed(endpoint_[from], endpoint_[to]);
  const std::uint64_t seq = transport_->next_seq(endpoint_[from], endpoint_[to]);
  if (!transport_->send(endpoint_[from], endpoint_[to], std::move(msg), wire::perf_name(m.perf)))
    return std::nullopt;
  return framed ? static_cast<std::int64_t>(seq) : -1;
}

bool Runtime::acknowledged(int from, int to, std::int64_t seq) const {
  return transport_->acknowledged(endpoint_[from], endpoint_[to], static_cast<std::uint64_t>(seq));
}

void Runtime::watch(int local, int peer, int delta) {
  transport_->watch(endpoint_[local], endpoint_[peer], delta);
}

void Runtime::shun(int local, int peer) { transport_->shun(endpoint_[local], endpoint_[peer]); }

void Runtime::wait_until(const std::function<bool()>& done, bool outermost) {
  while (true) {
    while (!requests_.empty()) {
      if (outermost && done()) return;
      Request r = std::move(requests_.front());
      requests_.pop_front();
      agent(r.to).run_request(r.from, std::move(r.msg));
    }
    if (done()) return;
    if (!sim.step()) TSTSIM_DEMAND_MSG(false, "delegation: protocol waits but no event is left");
  }
}

void Runtime::run(std::vector<int> team) {
  auto& op = *operators[mission_operator - num_platforms()];
  op.start(std::move(team));
  wait_until([&] { return op.finished(); }, true);
}

void Runtime::observe_check(const wire::Token& view, bool consistent) {
  const bool prerefused = audit_prerefused;
  audit_prerefused = false;
  if (!cfg.on_check) return;
  tst::Stn stn;
  for (int v = 0; v < pb.num_vars(); ++v) (void)stn.add_variable("v" + std::to_string(v));
  std::vector<Stored> all;
  for (const auto& p : platforms) p->collect_active(view, all);
  for (const Stored& c : all) {
    const tst::VarId from = c.from == kOriginVar ? tst::kOrigin : c.from + 1;
    const tst::VarId to = c.to == kOriginVar ? tst::kOrigin : c.to + 1;
    stn.add_constraint(from, to, c.w);
  }
  CheckObservation obs;
  obs.network = &stn;
  obs.consistent = consistent;
  obs.prerefused = prerefused;
  obs.earliest.assign(stn.num_variables(), 0);
  for (int v = 0; v < pb.num_vars(); ++v) {
    int owner = -1;
    const int node = pb.node_of_var(v);
    if (node >= 0) {
      owner = view.owner[node];
      if (owner < 0 || view.disc[node]) owner = -1;
    } else {
      owner = pb.platform_of_var(v);
    }
    obs.earliest[v + 1] = owner >= 0 ? platforms[owner]->label(v) : 0;
  }
  cfg.on_check(obs);
}

}  // namespace tstsim::delegation::detail
