// `tstsim bench allocate`: cpu time and messages of the distributed allocation on LogK-nP
// instances (table cost model shaped like the case study), a scaling sweep up to 200+ nodes x
// 10 platforms, and the auction strategy's makespan against the exhaustive optimum where the
// exhaustive search finishes, and the growth from 50 to about 1000 nodes on 20 platforms
// (`scale_1000x20_cpu_s`, `messages_per_node`, the `growth` table). Every row runs the paper's
// bid (`marginal`, whatever AllocationConfig's default); `trial_rows` add the trial-priced rule
// (`--bid trial`) on the growth instances up to 602 nodes, its makespan beside marginal's.
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "delegation/bid_rules.h"
#include "scenarios/cli/cli.h"
#include "scenarios/logistics.h"
#include "scenarios/runner.h"
#include "scenarios/scenario.h"

namespace tstsim::cli {
namespace {

struct Instance {
  std::unique_ptr<scenarios::Scenario> scenario;
  std::vector<delegation::TeamMember> team;
  std::vector<delegation::OperatorSpec> ops;
  std::string mission_operator;
};

Instance make_instance(int boxes, int platforms, std::uint64_t seed) {
  scenarios::LogisticsSpec spec;
  spec.boxes = boxes;
  spec.platforms = platforms;
  spec.seed = seed;
  spec.cost = "table";
  const nlohmann::json j = scenarios::make_logistics_scenario(spec);
  Instance in;
  in.scenario = scenarios::scenario_from_json(j, "bench", ".");
  in.team = scenarios::make_team(*in.scenario);
  in.ops = scenarios::make_operators(*in.scenario);
  for (auto& op : in.ops) op.script.clear();  // the allocation alone: approve the first proposal
  in.mission_operator = in.scenario->mission_operator;
  return in;
}

// The bid every row but the trial rows runs: the paper's (pinned, so the figures keep measuring
// the same protocol when the default rule changes).
constexpr delegation::BidRule kPaperBid = delegation::BidRule::kMarginal;

delegation::AllocationResult allocate(const Instance& in, delegation::Strategy s,
                                      std::uint64_t max_checks = 0,
                                      delegation::BidRule bid = kPaperBid) {
  delegation::AllocationConfig c;
  c.strategy = s;
  c.bid = bid;
  c.backtracking = delegation::Backtracking::kBackjump;
  c.seed = in.scenario->seed;
  c.link = in.scenario->link;
  c.mission_operator = in.mission_operator;
  c.record_trace = false;
  c.max_checks = max_checks;
  return delegation::allocate_mission(in.scenario->tst, in.team, in.ops, *in.scenario->cost_model,
                                      c);
}

// One growth row of the JSON: the run's bid, size, cpu, messages by kind, checks and makespan.
nlohmann::json row_json(delegation::BidRule bid, int boxes, int nodes, int platforms,
                        const delegation::AllocationResult& r) {
  const auto msgs = r.auction.messages + r.delegation.messages + r.constraint.messages;
  return {{"bid", std::string(delegation::to_string(bid))},
          {"boxes", boxes},
          {"nodes", nodes},
          {"platforms", platforms},
          {"cpu_s", r.cpu_time_s},
          {"messages", msgs},
          {"messages_auction", r.auction.messages},
          {"messages_delegation", r.delegation.messages},
          {"messages_constraint", r.constraint.messages},
          {"messages_per_node", static_cast<double>(msgs) / nodes},
          {"kB", static_cast<double>(r.total_bytes) / 1e3},
          {"checks", r.consistency_checks},
          {"checks_from_scratch", r.full_checks},
          {"checks_restored", r.restored_checks},
          {"positions_prerefused", r.prerefused_positions},
          {"anchor_proofs", r.anchor_proofs},
          {"makespan_s", static_cast<double>(r.makespan_ns) / 1e9},
          {"allocated", r.status == delegation::AllocationStatus::kAllocated}};
}

}  // namespace

nlohmann::json bench_allocate(std::ostream& out) { return bench_allocate(out, false); }

nlohmann::json bench_allocate(std::ostream& out, bool quick) {
  return bench_allocate(out, quick, false);
}

nlohmann::json bench_allocate(std::ostream& out, bool quick, bool only_scale) {
  nlohmann::json j;
  char line[256];
  j["bid"] = std::string(delegation::to_string(kPaperBid));
  out << "distributed allocation (auction strategy, backjumping, table cost model; bid "
      << delegation::to_string(kPaperBid) << " on every table but the trial rows)\n";
  out << "scenario      nodes  cpu_ms   A     D     C     kB     checks  backjumps  makespan_s\n";
  struct Case {
    const char* key;
    int boxes, platforms;
  };
  const std::vector<Case> cases = {
      {"log5_2p", 5, 2}, {"log5_4p", 5, 4}, {"log17_2p", 17, 2}, {"log17_4p", 17, 4}};
  for (const Case& c : cases) {
    if (only_scale) break;
    const Instance in = make_instance(c.boxes, c.platforms, 1);
    // Best of three runs (cpu time is noisy on a shared machine; the result is deterministic).
    delegation::AllocationResult r = allocate(in, delegation::Strategy::kAuction);
    double cpu = r.cpu_time_s;
    for (int rep = 0; rep < 2; ++rep)
      cpu = std::min(cpu, allocate(in, delegation::Strategy::kAuction).cpu_time_s);
    const int nodes = static_cast<int>(in.scenario->tst.size());
    std::snprintf(line, sizeof line,
                  "%-12s  %5d  %6.1f  %4llu  %4llu  %4llu  %6.1f  %6llu  %9llu  %10.1f%s\n", c.key,
                  nodes, cpu * 1e3, static_cast<unsigned long long>(r.auction.messages),
                  static_cast<unsigned long long>(r.delegation.messages),
                  static_cast<unsigned long long>(r.constraint.messages),
                  static_cast<double>(r.total_bytes) / 1e3,
                  static_cast<unsigned long long>(r.consistency_checks),
                  static_cast<unsigned long long>(r.backjumps),
                  static_cast<double>(r.makespan_ns) / 1e9,
                  r.status == delegation::AllocationStatus::kAllocated ? "" : "  (not allocated)");
    out << line;
    const std::string k = c.key;
    j[k + "_nodes"] = nodes;
    j[k + "_cpu_ms"] = cpu * 1e3;
    j[k + "_messages_auction"] = r.auction.messages;
    j[k + "_messages_delegation"] = r.delegation.messages;
    j[k + "_messages_constraint"] = r.constraint.messages;
    j[k + "_kB"] = static_cast<double>(r.total_bytes) / 1e3;
    j[k + "_checks"] = r.consistency_checks;
    j[k + "_makespan_s"] = static_cast<double>(r.makespan_ns) / 1e9;
    j[k + "_protocol_time_s"] = r.protocol_time.to_seconds();
    j[k + "_allocated"] = r.status == delegation::AllocationStatus::kAllocated;
  }

  out << "\nscaling sweep (auction, backjumping)\n";
  out << "boxes  platforms  nodes  cpu_s    messages  checks\n";
  struct Sweep {
    int boxes, platforms;
  };
  const std::vector<Sweep> sweep = {{9, 4}, {33, 6}, {49, 8}, {69, 10}};
  for (const Sweep& s : sweep) {
    if (only_scale) break;
    const Instance in = make_instance(s.boxes, s.platforms, 1);
    const delegation::AllocationResult r = allocate(in, delegation::Strategy::kAuction);
    const int nodes = static_cast<int>(in.scenario->tst.size());
    const auto msgs = r.auction.messages + r.delegation.messages + r.constraint.messages;
    std::snprintf(line, sizeof line, "%5d  %9d  %5d  %6.3f  %8llu  %6llu%s\n", s.boxes, s.platforms,
                  nodes, r.cpu_time_s, static_cast<unsigned long long>(msgs),
                  static_cast<unsigned long long>(r.consistency_checks),
                  r.status == delegation::AllocationStatus::kAllocated ? "" : "  (not allocated)");
    out << line;
    const std::string k = "scale_" + std::to_string(nodes) + "x" + std::to_string(s.platforms);
    j[k + "_cpu_s"] = r.cpu_time_s;
    j[k + "_messages"] = msgs;
    if (s.platforms == 10) {  // 69 boxes: 206 nodes, the "at least 200 x 10"
      TSTSIM_DEMAND(nodes >= 200);
      j["scale_200x10_cpu_s"] = r.cpu_time_s;
      j["scale_200x10_nodes"] = nodes;
    }
  }

  // Growth at study scale: 20 platforms, 50 to about 1000 nodes (333 boxes: 998 nodes);
  // --quick stops at 398 nodes.
  out << "\ngrowth (auction, backjumping, bid " << delegation::to_string(kPaperBid)
      << ", 20 platforms" << (quick ? ", quick: up to 400 nodes" : "") << ")\n";
  out << "boxes  nodes  platforms  cpu_s    A        D        C        messages  msg/node  kB      "
         "  checks  scratch  restored  prerefused  anchor\n";
  nlohmann::json growth = nlohmann::json::array();
  std::vector<std::int64_t> marginal_makespan_ns;  // by growth row, for the trial rows
  for (const int boxes : {17, 33, 69, 133, 201, 333}) {
    if (quick && boxes > 133) break;
    if (only_scale && boxes != 333) continue;
    constexpr int kPlatforms = 20;
    const Instance in = make_instance(boxes, kPlatforms, 1);
    const delegation::AllocationResult r = allocate(in, delegation::Strategy::kAuction);
    const int nodes = static_cast<int>(in.scenario->tst.size());
    const auto msgs = r.auction.messages + r.delegation.messages + r.constraint.messages;
    const double per_node = static_cast<double>(msgs) / nodes;
    std::snprintf(
        line, sizeof line,
        "%5d  %5d  %9d  %7.3f  %7llu  %7llu  %7llu  %8llu  %8.1f  %8.1f  %6llu  %7llu  %8llu  "
        "%10llu  "
        "%6llu%s\n",
        boxes, nodes, kPlatforms, r.cpu_time_s, static_cast<unsigned long long>(r.auction.messages),
        static_cast<unsigned long long>(r.delegation.messages),
        static_cast<unsigned long long>(r.constraint.messages),
        static_cast<unsigned long long>(msgs), per_node, static_cast<double>(r.total_bytes) / 1e3,
        static_cast<unsigned long long>(r.consistency_checks),
        static_cast<unsigned long long>(r.full_checks),
        static_cast<unsigned long long>(r.restored_checks),
        static_cast<unsigned long long>(r.prerefused_positions),
        static_cast<unsigned long long>(r.anchor_proofs),
        r.status == delegation::AllocationStatus::kAllocated ? "" : "  (not allocated)");
    out << line;
    marginal_makespan_ns.push_back(r.makespan_ns);
    growth.push_back(row_json(kPaperBid, boxes, nodes, kPlatforms, r));
    if (boxes == 333) {  // the "about 1000 nodes on 20 platforms"
      TSTSIM_DEMAND(nodes >= 990 && nodes <= 1010);
      j["scale_1000x20_cpu_s"] = r.cpu_time_s;
      j["scale_1000x20_nodes"] = nodes;
      j["scale_1000x20_messages"] = msgs;
      j["scale_1000x20_allocated"] = r.status == delegation::AllocationStatus::kAllocated;
      j["messages_per_node"] = per_node;
    }
  }
  j["growth"] = growth;
  j["quick"] = quick;
  j["only_scale"] = only_scale;

  // The trial-priced rule on the same instances: far better makespans at scale, at many more
  // messages (every position and every capable bidder is priced by a checked trial insertion).
  // 602 nodes keeps the whole bench near 20 cpu s, 1 minute wall at load 10 (602 nodes: 11.7 cpu
  // s, growing as about the 2.7th power of the nodes from 398; 998 nodes would add 45-55 cpu s,
  // over 2 minutes wall here); --quick: up to 206 nodes.
  out << "\ngrowth, trial-priced bid (auction, backjumping, bid trial, 20 platforms"
      << (quick ? ", quick: up to 206 nodes" : "") << ")\n";
  out << "boxes  nodes  platforms  cpu_s     messages  msg/node  checks  makespan_s  "
         "marginal_makespan_s  marginal_cpu_s  marginal_messages\n";
  nlohmann::json trial_rows = nlohmann::json::array();
  std::size_t row = 0;
  for (const int boxes : {17, 33, 69, 133, 201}) {
    if (quick && boxes > 69) break;
    if (only_scale) break;
    constexpr int kPlatforms = 20;
    const Instance in = make_instance(boxes, kPlatforms, 1);
    const delegation::AllocationResult r =
        allocate(in, delegation::Strategy::kAuction, 0, delegation::BidRule::kTrial);
    const int nodes = static_cast<int>(in.scenario->tst.size());
    const auto msgs = r.auction.messages + r.delegation.messages + r.constraint.messages;
    const nlohmann::json& m = growth.at(row);
    TSTSIM_DEMAND(m.at("nodes").get<int>() == nodes);
    const double marginal_makespan_s = static_cast<double>(marginal_makespan_ns.at(row)) / 1e9;
    ++row;
    std::snprintf(line, sizeof line,
                  "%5d  %5d  %9d  %7.3f  %9llu  %8.1f  %6llu  %10.1f  %19.1f  %14.3f  %17llu%s\n",
                  boxes, nodes, kPlatforms, r.cpu_time_s, static_cast<unsigned long long>(msgs),
                  static_cast<double>(msgs) / nodes,
                  static_cast<unsigned long long>(r.consistency_checks),
                  static_cast<double>(r.makespan_ns) / 1e9, marginal_makespan_s,
                  m.at("cpu_s").get<double>(), m.at("messages").get<unsigned long long>(),
                  r.status == delegation::AllocationStatus::kAllocated ? "" : "  (not allocated)");
    out << line;
    nlohmann::json t = row_json(delegation::BidRule::kTrial, boxes, nodes, kPlatforms, r);
    t["marginal_makespan_s"] = marginal_makespan_s;
    t["marginal_cpu_s"] = m.at("cpu_s");
    t["marginal_messages"] = m.at("messages");
    trial_rows.push_back(std::move(t));
    const std::string k = "trial_scale_" + std::to_string(nodes) + "x" + std::to_string(kPlatforms);
    j[k + "_cpu_s"] = r.cpu_time_s;
    j[k + "_messages"] = msgs;
    j[k + "_makespan_s"] = static_cast<double>(r.makespan_ns) / 1e9;
  }
  j["trial_rows"] = trial_rows;

  out << "\nauction vs exhaustive (branch and bound, at most 200000 consistency checks)\n";
  out << "scenario     auction_s  exhaustive_s  finished  checks\n";
  struct Small {
    const char* key;
    int boxes, platforms;
  };
  for (const Small& c : std::vector<Small>{
           {"log1_2p", 1, 2}, {"log2_2p", 2, 2}, {"log3_3p", 3, 3}, {"log5_2p", 5, 2}}) {
    if (only_scale) break;
    const Instance in = make_instance(c.boxes, c.platforms, 1);
    const auto a = allocate(in, delegation::Strategy::kAuction);
    const auto e = allocate(in, delegation::Strategy::kExhaustive, 200000);
    const bool finished = e.status == delegation::AllocationStatus::kAllocated;
    std::snprintf(line, sizeof line, "%-11s  %9.1f  %12.1f  %8s  %6llu\n", c.key,
                  static_cast<double>(a.makespan_ns) / 1e9,
                  static_cast<double>(e.makespan_ns) / 1e9, finished ? "yes" : "no",
                  static_cast<unsigned long long>(e.consistency_checks));
    out << line;
    const std::string k = std::string(c.key);
    j[k + "_auction_makespan_s"] = static_cast<double>(a.makespan_ns) / 1e9;
    j[k + "_exhaustive_makespan_s"] = static_cast<double>(e.makespan_ns) / 1e9;
    j[k + "_exhaustive_finished"] = finished;
  }
  return j;
}

}  // namespace tstsim::cli
