#include "delegation/allocator.h"

#include <algorithm>
#include <ctime>
#include <set>

#include "common/error.h"
#include "delegation/operator_agent.h"
#include "delegation/platform_agent.h"
#include "delegation/problem.h"
#include "delegation/runtime.h"
#include "des/random.h"

namespace tstsim::delegation {

std::string_view to_string(Strategy s) {
  switch (s) {
    case Strategy::kAuction:
      return "auction";
    case Strategy::kRandom:
      return "random";
    case Strategy::kExhaustive:
      return "exhaustive";
  }
  return "?";
}

std::string_view to_string(Backtracking b) {
  return b == Backtracking::kBackjump ? "backjump" : "chronological";
}

std::string_view to_string(AllocationStatus s) {
  switch (s) {
    case AllocationStatus::kAllocated:
      return "allocated";
    case AllocationStatus::kNoAllocation:
      return "no_allocation";
    case AllocationStatus::kSearchLimit:
      return "search_limit";
  }
  return "?";
}

Strategy strategy_from_string(std::string_view text, const std::string& where) {
  if (text == "auction") return Strategy::kAuction;
  if (text == "random") return Strategy::kRandom;
  if (text == "exhaustive") return Strategy::kExhaustive;
  throw InputError(where, "unknown strategy '" + std::string(text) +
                              "' (expected auction, random or exhaustive)");
}

Backtracking backtracking_from_string(std::string_view text, const std::string& where) {
  if (text == "backjump") return Backtracking::kBackjump;
  if (text == "chronological") return Backtracking::kChronological;
  throw InputError(where, "unknown backtracking '" + std::string(text) +
                              "' (expected backjump or chronological)");
}

vehicles::ActionRequest action_request(const tst::Node& node) {
  vehicles::ActionRequest r;
  r.type = node.action;
  // The node's own capabilities replace its action type's defaults (empty: the defaults).
  r.capabilities = node.capabilities;
  for (const auto& [key, p] : node.params) {
    if (p.kind == tst::Param::Kind::kText) {
      if (key == "from")
        r.from = p.text;
      else if (key == "to")
        r.to = p.text;
      else if (key == "area")
        r.area = p.text;
      else if (key == "place")
        r.to = p.text;
      else if (key == "box")
        r.box = p.text;
      else if (key == "carrier")
        r.carrier = p.text;
    } else if (p.kind == tst::Param::Kind::kPoint && key == "to" && p.point.size() >= 2) {
      r.to_position = vehicles::Vec3{p.point[0], p.point[1], p.point.size() > 2 ? p.point[2] : 0.0};
    } else if (p.kind == tst::Param::Kind::kPolygon && key == "area") {
      for (const auto& v : p.polygon) r.polygon.push_back({v.x, v.y});
    } else if (p.kind == tst::Param::Kind::kNumber) {
      if (key == "speed")
        r.speed_mps = p.number;
      else if (key == "altitude")
        r.altitude_agl_m = p.number;
    } else if (p.kind == tst::Param::Kind::kRange) {
      // An open range: the platform picks; the cost model caps at the model's speed.
      if (key == "speed")
        r.speed_mps = p.max;
      else if (key == "altitude")
        r.altitude_agl_m = p.min;
    }
  }
  return r;
}

namespace {

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

AllocationResult run(des::Simulator& sim, des::Network& net, const tst::Tst& tst,
                     const std::map<tst::NodeId, FixedNode>& fixed, des::Time now,
                     const std::vector<TeamMember>& team_in,
                     const std::vector<OperatorSpec>& operators, const vehicles::CostModel& cost,
                     const AllocationConfig& config, bool tree_order) {
  const double cpu0 = thread_cpu_s();
  if (tst.empty()) throw InputError("tst", "empty TST");
  if (operators.empty()) throw InputError("operators", "no operator");
  std::vector<TeamMember> team = team_in;
  std::set<std::string> names;
  for (auto& m : team) {
    if (m.operator_name.empty()) m.operator_name = m.model.operator_name;
    if (!names.insert(m.model.name).second)
      throw InputError("fleet", "duplicate platform name '" + m.model.name + "'");
  }
  int mission_op = -1;
  for (std::size_t o = 0; o < operators.size(); ++o) {
    if (!names.insert(operators[o].name).second)
      throw InputError("operators", "name '" + operators[o].name + "' used twice");
    if (operators[o].name == config.mission_operator) mission_op = static_cast<int>(o);
  }
  if (config.mission_operator.empty()) mission_op = 0;
  if (mission_op < 0)
    throw InputError("mission_operator", "unknown operator '" + config.mission_operator + "'");
  for (const auto& op : operators)
    for (const auto& s : op.script) {
      if (s.kind != OperatorScriptStep::Kind::kBorrow &&
          s.kind != OperatorScriptStep::Kind::kWithdraw)
        continue;
      bool ok = false;
      for (const auto& m : team) ok |= m.model.name == s.platform;
      if (!ok)
        throw InputError("operator " + op.name + " script",
                         "unknown platform '" + s.platform + "'");
      if (s.kind == OperatorScriptStep::Kind::kBorrow) {
        bool lender = false;
        for (const auto& o2 : operators) lender |= o2.name == s.from;
        if (!lender)
          throw InputError("operator " + op.name + " script",
                           "unknown lending operator '" + s.from + "'");
      }
    }

  // kOrdered auctions in most_constrained_first's pre-order (bid_rules.h; the random strategy,
  // which takes no bids, keeps the TST's); results are listed in the TST's own pre-order
  // whatever the search's. Coalition nodes first where the order is free, for the auction that
  // prices them by trials (coalition.h, allocation_order).
  const bool reorder = orders_nodes(config.bid) && config.strategy != Strategy::kRandom;
  const tst::Tst ordered = reorder ? most_constrained_first(tst) : tst::Tst{};
  const bool coalitions_first =
      config.strategy == Strategy::kAuction && prices_candidates(config.bid) && !tree_order;
  const detail::Problem pb = detail::make_problem(reorder ? ordered : tst, team, operators, fixed,
                                                  now.count_ns(), coalitions_first);
  const auto base_a = net.counters("auction");
  const auto base_d = net.counters("delegation");
  const auto base_c = net.counters("constraint");
  // --improve: the exhaustive strategy's branch and bound from the first (auction) allocation.
  AllocationConfig cfg = config;
  if (config.improve.active() && cfg.strategy == Strategy::kAuction)
    cfg.strategy = Strategy::kExhaustive;
  detail::Runtime rt(sim, net, pb, cost, cfg, team, operators, mission_op);
  std::vector<int> initial;
  for (int p = 0; p < static_cast<int>(team.size()); ++p)
    if (team[p].available && team[p].operator_name == operators[mission_op].name)
      initial.push_back(p);
  rt.run(initial);

  AllocationResult r;
  const auto& op = *rt.operators[mission_op];
  r.proposals = op.records;
  r.protocol_time = op.last_received;
  r.seed = config.seed;
  r.strategy = config.strategy;
  r.backtracking = config.backtracking;
  r.bid = config.bid;
  r.improve = config.improve;
  r.lookahead = config.lookahead;
  r.lookahead_groups = rt.stats.lookahead_groups;
  r.lookahead_taken = rt.stats.lookahead_taken;
  r.backtracks = rt.stats.backtracks;
  r.backjumps = rt.stats.backjumps;
  r.nodes_skipped = rt.stats.skipped;
  r.consistency_checks = rt.stats.checks;
  r.full_checks = rt.stats.full_checks;
  r.restored_checks = rt.stats.restored_checks;
  r.replaced_implied = rt.stats.replaced_implied;
  r.replaced_not_implied = rt.stats.replaced_not_implied;
  r.prerefused_positions = rt.stats.prerefused;
  r.quick_trial_positions = rt.stats.quick_trials;
  for (const auto& p : rt.platforms) r.anchor_proofs += p->anchor_proofs();
  r.trace = std::move(rt.trace);
  r.performative_of_message = std::move(rt.performative_of);
  for (int p : op.team) r.team.push_back(team[p].model.name);
  if (op.deadline >= 0) r.deadline_ns = op.deadline;
  auto delta = [](const des::CategoryCounters& now_c, const des::CategoryCounters& base) {
    return CategoryStats{now_c.sent_messages - base.sent_messages,
                         now_c.sent_bytes - base.sent_bytes};
  };
  r.auction = delta(net.counters("auction"), base_a);
  r.delegation = delta(net.counters("delegation"), base_d);
  r.constraint = delta(net.counters("constraint"), base_c);
  r.total_bytes = r.auction.bytes + r.delegation.bytes + r.constraint.bytes;
  r.transport = rt.transport_stats();
  if (op.final_proposal && op.final_proposal->found) {
    const auto& f = *op.final_proposal;
    r.status = AllocationStatus::kAllocated;
    for (const tst::NodeId id : tst.preorder()) {
      const int i = pb.index_of[id];
      r.allocation[id] = team[f.owner[i]].model.name;
      ScheduledNode s;
      s.node = id;
      s.name = pb.name[i];
      s.platform = team[f.owner[i]].model.name;
      s.primitive = pb.primitive[i] != 0;
      s.start_ns = f.ts[i];
      s.end_ns = f.te[i];
      if (pb.coalition(i)) {
        for (const auto& [p, line] : f.timelines)  // by platform id: fleet order
          if (std::find(line.begin(), line.end(), i) != line.end())
            s.members.push_back(team[p].model.name);
        r.members[id] = s.members;
      } else if (!pb.fixed_members[i].empty()) {
        // A coalition node pinned in time (done or running): on no timeline, kept by its members.
        for (int p : pb.fixed_members[i]) s.members.push_back(team[p].model.name);
        r.members[id] = s.members;
      }
      r.schedule.push_back(s);
    }
    for (const auto& [p, line] : f.timelines) {
      auto& out = r.timelines[team[p].model.name];
      for (int i : line) out.push_back(pb.order[i]);
      r.platform_completion_ns[team[p].model.name] = f.completion.at(p);
    }
    r.makespan_ns = f.makespan;
  } else {
    r.status = op.limit_hit ? AllocationStatus::kSearchLimit : AllocationStatus::kNoAllocation;
    if (r.status == AllocationStatus::kNoAllocation && op.failed_node >= 0)
      r.failed_node = pb.order[op.failed_node];
    if (r.status == AllocationStatus::kNoAllocation && op.failure_level >= 0)
      r.failure_level = pb.order[op.failure_level];
  }
  const bool budget_only = config.improve.active() && config.max_checks == 0;
  if (op.limit_hit && cfg.strategy == Strategy::kExhaustive &&
      r.status == AllocationStatus::kAllocated && !budget_only)
    r.status = AllocationStatus::kSearchLimit;
  r.exhausted = cfg.strategy == Strategy::kExhaustive && !op.limit_hit &&
                r.status == AllocationStatus::kAllocated && op.unreachable_found.empty();
  for (int p : op.unreachable_found) r.unreachable.push_back(team[p].model.name);
  r.no_answer = op.no_answer;
  r.cpu_time_s = thread_cpu_s() - cpu0;
  return r;
}

/// AllocationConfig::coalition_order's portfolio applies: the ordered rule's auction in a
/// mission with coalition nodes whose operators approve the first proposal (a script of
/// approvals only).
bool portfolio(const tst::Tst& tst, const std::vector<OperatorSpec>& operators,
               const AllocationConfig& config) {
  if (config.coalition_order != CoalitionOrder::kPortfolio ||
      config.strategy != Strategy::kAuction || config.bid != BidRule::kOrdered ||
      config.improve.active())
    return false;
  for (const OperatorSpec& o : operators)
    for (const OperatorScriptStep& step : o.script)
      if (step.kind != OperatorScriptStep::Kind::kApprove) return false;
  const std::vector<tst::NodeId> nodes = tst.preorder();
  return std::any_of(nodes.begin(), nodes.end(),
                     [&](tst::NodeId id) { return tst.node(id).coalition.has_value(); });
}

/// The better of two searches of one mission (the smaller makespan, `first` on a tie), with
/// what both spent: messages, checks, search counters, cpu time, the trace of both; the
/// protocol time is the second's (it ran after the first on the same simulator).
AllocationResult better_of(AllocationResult first, AllocationResult second) {
  const bool take_second =
      second.status == AllocationStatus::kAllocated && second.makespan_ns < first.makespan_ns;
  AllocationResult& kept = take_second ? second : first;
  const AllocationResult& other = take_second ? first : second;
  const auto add = [](CategoryStats& x, const CategoryStats& y) {
    x.messages += y.messages;
    x.bytes += y.bytes;
  };
  add(kept.auction, other.auction);
  add(kept.delegation, other.delegation);
  add(kept.constraint, other.constraint);
  kept.total_bytes = kept.auction.bytes + kept.delegation.bytes + kept.constraint.bytes;
  for (auto f :
       {&des::ReliableStats::frames, &des::ReliableStats::retransmissions,
        &des::ReliableStats::acks, &des::ReliableStats::probes, &des::ReliableStats::duplicates,
        &des::ReliableStats::held_back, &des::ReliableStats::stale, &des::ReliableStats::give_ups})
    kept.transport.*f += other.transport.*f;
  kept.backtracks += other.backtracks;
  kept.backjumps += other.backjumps;
  kept.nodes_skipped += other.nodes_skipped;
  kept.consistency_checks += other.consistency_checks;
  kept.full_checks += other.full_checks;
  kept.restored_checks += other.restored_checks;
  kept.replaced_implied += other.replaced_implied;
  kept.replaced_not_implied += other.replaced_not_implied;
  kept.prerefused_positions += other.prerefused_positions;
  kept.quick_trial_positions += other.quick_trial_positions;
  kept.anchor_proofs += other.anchor_proofs;
  kept.protocol_time = std::max(first.protocol_time, second.protocol_time);
  kept.cpu_time_s = first.cpu_time_s + second.cpu_time_s;
  std::vector<std::string> trace = std::move(first.trace);
  trace.insert(trace.end(), second.trace.begin(), second.trace.end());
  std::map<std::uint64_t, std::string> perf = std::move(first.performative_of_message);
  perf.insert(second.performative_of_message.begin(), second.performative_of_message.end());
  kept.trace = std::move(trace);
  kept.performative_of_message = std::move(perf);
  return std::move(kept);
}

/// run() under AllocationConfig::coalition_order (a repair, with fixed nodes, takes one order).
AllocationResult run_orders(des::Simulator& sim, des::Network& net, const tst::Tst& tst,
                            const std::map<tst::NodeId, FixedNode>& fixed, des::Time now,
                            const std::vector<TeamMember>& team,
                            const std::vector<OperatorSpec>& operators,
                            const vehicles::CostModel& cost, const AllocationConfig& config) {
  const bool tree_order = config.coalition_order == CoalitionOrder::kTreeOrder;
  AllocationResult first =
      run(sim, net, tst, fixed, now, team, operators, cost, config, tree_order);
  if (!fixed.empty() || !portfolio(tst, operators, config) ||
      first.status != AllocationStatus::kAllocated)
    return first;
  AllocationResult second = run(sim, net, tst, fixed, now, team, operators, cost, config, true);
  return better_of(std::move(first), std::move(second));
}

}  // namespace

nlohmann::json to_json(const AllocationResult& r, const tst::Tst& tst) {
  using nlohmann::json;
  auto node_name = [&](tst::NodeId id) {
    return tst.contains(id) ? tst.node(id).name : std::to_string(id);
  };
  json alloc = json::object();
  for (const auto& [id, p] : r.allocation) alloc[node_name(id)] = p;
  json sched = json::array();
  for (const auto& s : r.schedule) {
    sched.push_back({{"node", s.name.empty() ? node_name(s.node) : s.name},
                     {"platform", s.platform},
                     {"primitive", s.primitive},
                     {"start_s", static_cast<double>(s.start_ns) / 1e9},
                     {"end_s", static_cast<double>(s.end_ns) / 1e9},
                     {"start_ns", s.start_ns},
                     {"end_ns", s.end_ns}});
    if (!s.members.empty()) sched.back()["members"] = s.members;  // coalition nodes only
  }
  json tl = json::object();
  for (const auto& [p, line] : r.timelines) {
    json a = json::array();
    for (auto id : line) a.push_back(node_name(id));
    tl[p] = a;
  }
  json completion = json::object();
  for (const auto& [p, t] : r.platform_completion_ns) completion[p] = static_cast<double>(t) / 1e9;
  json props = json::array();
  for (const auto& p : r.proposals)
    props.push_back({{"index", p.index},
                     {"found", p.found},
                     {"makespan_s", static_cast<double>(p.makespan_ns) / 1e9},
                     {"approved", p.approved},
                     {"reason", p.reason},
                     {"received_s", p.received.to_seconds()}});
  json team = json::array();
  for (const auto& t : r.team) team.push_back(t);
  json members = json::object();
  for (const auto& [id, m] : r.members) members[node_name(id)] = m;
  json j = {
      {"status", std::string(to_string(r.status))},
      {"allocation", alloc},
      {"timelines", tl},
      {"schedule", sched},
      {"completion_s", completion},
      {"makespan_s", static_cast<double>(r.makespan_ns) / 1e9},
      {"messages",
       {{"auction", r.auction.messages},
        {"delegation", r.delegation.messages},
        {"constraint", r.constraint.messages},
        {"bytes", r.total_bytes},
        {"auction_bytes", r.auction.bytes},
        {"delegation_bytes", r.delegation.bytes},
        {"constraint_bytes", r.constraint.bytes},
        {"retransmissions", r.transport.retransmissions},
        {"transport_acks", r.transport.acks},
        {"probes", r.transport.probes},
        {"stale_frames", r.transport.stale}}},
      {"backjumps", r.backjumps},
      {"backtracks", r.backtracks},
      {"nodes_skipped", r.nodes_skipped},
      {"consistency_checks", r.consistency_checks},
      {"full_checks", r.full_checks},
      {"restored_checks", r.restored_checks},
      {"prerefused_positions", r.prerefused_positions},
      {"anchor_proofs", r.anchor_proofs},
      {"protocol_time_s", r.protocol_time.to_seconds()},
      {"cpu_time_s", r.cpu_time_s},
      {"seed", r.seed},
      {"strategy", std::string(to_string(r.strategy))},
      {"backtracking", std::string(to_string(r.backtracking))},
      {"team", team},
      {"proposals", props},
  };
  if (!members.empty()) j["members"] = members;  // coalition node -> members, fleet order
  if (r.deadline_ns) j["deadline_s"] = static_cast<double>(*r.deadline_ns) / 1e9;
  if (r.bid != BidRule::kMarginal) j["bid"] = std::string(to_string(r.bid));
  if (r.improve.active()) j["improve"] = to_string(r.improve);
  if (r.lookahead) j["lookahead"] = {{"groups", r.lookahead_groups}, {"taken", r.lookahead_taken}};
  if (r.improve.active() || r.strategy == Strategy::kExhaustive) j["exhausted"] = r.exhausted;
  json unreachable = json::array();
  for (const auto& p : r.unreachable) unreachable.push_back(p);
  j["unreachable"] = unreachable;
  const auto node_or_null = [&](tst::NodeId id) {
    return id == tst::kNoNode ? json(nullptr) : json(node_name(id));
  };
  j["failed_node"] = node_or_null(r.failed_node);
  j["failure_level"] = node_or_null(r.failure_level);
  if (!r.no_answer.empty()) j["no_answer"] = r.no_answer;
  return j;
}

nlohmann::json to_json(const AllocationResult& r) { return to_json(r, tst::Tst{}); }

AllocationResult allocate_mission(des::Simulator& sim, des::Network& net, const tst::Tst& tst,
                                  const std::vector<TeamMember>& team,
                                  const std::vector<OperatorSpec>& operators,
                                  const vehicles::CostModel& cost, const AllocationConfig& config) {
  return run_orders(sim, net, tst, {}, des::Time::zero(), team, operators, cost, config);
}

AllocationResult allocate_mission(const tst::Tst& tst, const std::vector<TeamMember>& team,
                                  const std::vector<OperatorSpec>& operators,
                                  const vehicles::CostModel& cost, const AllocationConfig& config) {
  des::Simulator sim;
  des::Network net(sim, des::RandomStream::derive(config.seed, "delegation/network"), config.link);
  return run_orders(sim, net, tst, {}, des::Time::zero(), team, operators, cost, config);
}

AllocationResult reallocate(des::Simulator& sim, des::Network& net, const tst::Tst& tst,
                            const std::map<tst::NodeId, FixedNode>& fixed, des::Time now,
                            const std::vector<TeamMember>& team,
                            const std::vector<OperatorSpec>& operators,
                            const vehicles::CostModel& cost, const AllocationConfig& config) {
  return run_orders(sim, net, tst, fixed, now, team, operators, cost, config);
}

}  // namespace tstsim::delegation
