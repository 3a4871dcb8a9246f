// Who knows what: the node started / done news each platform learns, and the execution messages
// that carry it over the radio (re-sent every kRetransmitNs until acknowledged).
#include <sstream>

#include "scenarios/execution/executor.h"

namespace tstsim::scenarios::execution {

// ---------------------------------------------------------------------------------------------
// Knowledge over the network

void Executor::attach_receivers() {
  for (const auto& name : team_) {
    net_.set_receiver(agents_[name]->endpoint, [this, name](const des::Delivery& d) {
      const std::string from = net_.endpoint_name(d.from).substr(5);
      std::string text(d.message.payload.begin(), d.message.payload.end());
      at(d.received.count_ns(), [this, name, from, text] { on_exec_message(name, from, text); });
    });
  }
}

void Executor::learn(Agent& ag, NodeId x, bool start, std::int64_t t) {
  auto& k = ag.known[x];
  if (start) {
    if (!k.first) k.first = t;
  } else {
    if (!k.second) k.second = t;
  }
}

void Executor::announce(Agent& ag, NodeId n, bool start, std::int64_t t) {
  const std::string text =
      std::string(start ? "started " : "done ") + tst_.node(n).name + " " + std::to_string(t);
  for (const auto& other : team_) {
    if (other == ag.name || !agents_[other]->alive) continue;
    sends_.push_back(std::make_unique<PendingSend>(PendingSend{other, text, 0, false}));
    PendingSend* p = sends_.back().get();
    send_exec(ag.name, p);
  }
}

void Executor::send_exec(const std::string& from, PendingSend* p) {
  Agent* a = agent(from);
  Agent* b = agent(p->to);
  if (!a || !b || !a->alive || !b->alive || p->acked) return;
  ++p->tries;
  ++result_.execution_messages;
  des::Message m{"execution", std::vector<std::uint8_t>(p->text.begin(), p->text.end())};
  if (sim_.now().count_ns() < now()) sim_.run_until(des::Time::ns(now()));
  net_.send(a->endpoint, b->endpoint, std::move(m));
  if (p->tries < kMaxRetransmits) {
    at(now() + kRetransmitNs, [this, from, p] { send_exec(from, p); });
  }
}

void Executor::on_exec_message(const std::string& to, const std::string& from,
                               const std::string& text) {
  Agent* ag = agent(to);
  if (!ag || !ag->alive) return;
  std::istringstream in(text);
  std::string verb, node;
  std::int64_t t = 0;
  in >> verb >> node >> t;
  if (verb == "ack") {
    for (auto& p : sends_)
      if (!p->acked && p->to == from && p->text == text.substr(4)) p->acked = true;
    return;
  }
  // Acknowledge (acks are not re-sent: the sender re-sends the original until one arrives).
  if (Agent* src = agent(from); src && src->alive) {
    const std::string ack = "ack " + text;
    ++result_.execution_messages;
    net_.send(ag->endpoint, src->endpoint,
              {"execution", std::vector<std::uint8_t>(ack.begin(), ack.end())});
  }
  const auto id = tst_.find(node);
  if (!id) return;
  learn(*ag, *id, verb == "started", t);
  if (ag->phase == Phase::kReady) try_start(*ag);
}

}  // namespace tstsim::scenarios::execution
