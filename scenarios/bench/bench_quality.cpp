// `tstsim bench quality [--json] [--instances N]`: allocation quality against the optimum.
// Generated MRTA instances (8 tasks, 3 robots, 3 skills, 3 precedence pairs, one skill per robot
// so the split of multi-skill tasks is exact) plus the Table 1 families (LogK-nP, table cost
// model): each run's makespan against the exhaustive strategy's optimum (its branch and bound
// finished; an instance where it did not is left out of the gaps and counted).
//
// A run is one QualityRun (strategy, bid rule, improve budget): adding a bid rule or an improve
// budget is one more entry in runs(), wired in configure(). Every answer of every run is checked
// by the independent verifier (scenarios/verification.h); one it rejects stops the bench.
#include <algorithm>
#include <cstdio>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include <stdexcept>

#include "common/error.h"
#include "delegation/allocator.h"
#include "scenarios/cli/cli.h"
#include "scenarios/logistics.h"
#include "scenarios/mrta/mrta_instance.h"
#include "scenarios/mrta/mrta_scenario.h"
#include "scenarios/optimality.h"
#include "scenarios/runner.h"
#include "scenarios/scenario.h"
#include "scenarios/verification.h"

namespace tstsim::cli {
namespace {

/// One way of allocating that is measured against the optimum.
struct QualityRun {
  std::string key;  ///< figure prefix: "auction" -> auction_gap_mean_pct, ...
  delegation::Strategy strategy = delegation::Strategy::kAuction;
  /// Bid rule ("" = the allocator's default, `--bid` unset).
  std::string bid;
  /// Improve budget (`--improve messages=N`) as a multiple of the messages the same auction
  /// spent on this instance without improving (0 = no improvement phase).
  double improve_budget_x_auction_messages = 0.0;
  bool available = true;   ///< false: a run whose figures are null
  bool lookahead = false;  ///< look-ahead bids for sub-TSTs (`--lookahead`)
  /// The ordered rule's auction orders in missions with coalition nodes (coalition.h).
  delegation::CoalitionOrder coalition_order = delegation::CoalitionOrder::kPortfolio;
};

const std::vector<QualityRun>& runs() {
  using delegation::Strategy;
  // key, strategy, bid rule, improve budget (x the auction's messages), available
  static const std::vector<QualityRun> kRuns = {
      {"auction", Strategy::kAuction, "", 0.0, true},
      {"random", Strategy::kRandom, "", 0.0, true},
      {"marginal", Strategy::kAuction, "marginal", 0.0, true},
      {"bid_makespan", Strategy::kAuction, "makespan", 0.0, true},
      {"bid_scarce", Strategy::kAuction, "scarce", 0.0, true},
      {"network", Strategy::kAuction, "network", 0.0, true},
      {"improve", Strategy::kAuction, "", 10.0, true},
      {"lookahead", Strategy::kAuction, "", 0.0, true, true},
      {"trial", Strategy::kAuction, "trial", 0.0, true},
      {"improve_trial", Strategy::kAuction, "trial", 10.0, true},
      {"ordered", Strategy::kAuction, "ordered", 0.0, true},
      {"improve_ordered", Strategy::kAuction, "ordered", 10.0, true},
  };
  return kRuns;
}

struct Instance {
  std::string family;
  std::uint64_t seed = 0;
  std::unique_ptr<scenarios::Scenario> scenario;
  std::vector<delegation::TeamMember> team;
  std::vector<delegation::OperatorSpec> ops;
};

Instance load(const std::string& family, std::uint64_t seed, const nlohmann::json& doc) {
  Instance in;
  in.family = family;
  in.seed = seed;
  in.scenario = scenarios::scenario_from_json(doc, "bench-quality#", ".");
  in.team = scenarios::make_team(*in.scenario);
  in.ops = scenarios::make_operators(*in.scenario);
  for (auto& op : in.ops) op.script.clear();  // the allocation alone: approve the first proposal
  return in;
}

delegation::AllocationConfig configure(const Instance& in, const QualityRun& run,
                                       std::uint64_t max_checks, std::uint64_t auction_messages) {
  delegation::AllocationConfig c;
  c.strategy = run.strategy;
  c.backtracking = delegation::Backtracking::kBackjump;
  c.seed = in.scenario->seed;
  c.link = in.scenario->link;
  c.mission_operator = in.scenario->mission_operator;
  c.record_trace = false;
  c.max_checks = max_checks;
  c.lookahead = run.lookahead;
  c.coalition_order = run.coalition_order;
  if (!run.bid.empty()) c.bid = delegation::bid_rule_from_string(run.bid, "bench quality");
  if (run.improve_budget_x_auction_messages > 0) {
    c.improve.kind = delegation::ImproveBudget::Kind::kMessages;
    c.improve.count = std::max<std::uint64_t>(
        1, static_cast<std::uint64_t>(run.improve_budget_x_auction_messages *
                                      static_cast<double>(auction_messages)));
  }
  return c;
}

/// One allocation of `in` by `run`; `auction_messages` (the plain auction's message count on
/// this instance) scales an improve budget.
delegation::AllocationResult allocate(const Instance& in, const QualityRun& run,
                                      std::uint64_t max_checks = 0,
                                      std::uint64_t auction_messages = 0) {
  return delegation::allocate_mission(in.scenario->tst, in.team, in.ops, *in.scenario->cost_model,
                                      configure(in, run, max_checks, auction_messages));
}

std::uint64_t messages(const delegation::AllocationResult& r) {
  return r.auction.messages + r.delegation.messages + r.constraint.messages;
}

/// Gaps of one run over a set of instances.
struct GapStats {
  std::vector<double> gaps_pct;
  [[nodiscard]] double mean() const {
    double s = 0;
    for (double g : gaps_pct) s += g;
    return gaps_pct.empty() ? 0.0 : s / static_cast<double>(gaps_pct.size());
  }
  [[nodiscard]] double min() const {
    return gaps_pct.empty() ? 0.0 : *std::min_element(gaps_pct.begin(), gaps_pct.end());
  }
  [[nodiscard]] double within(double pct) const {
    std::size_t k = 0;
    for (double g : gaps_pct) k += g <= pct + 1e-9 ? 1 : 0;
    return gaps_pct.empty() ? 0.0 : static_cast<double>(k) / static_cast<double>(gaps_pct.size());
  }
};

/// Figures of one family (or of all instances).
struct FamilyStats {
  int instances = 0;
  int optimum_proven = 0;
  int not_allocated = 0;  ///< a run that found no allocation where the optimum exists
  int verified = 0;       ///< answers the independent verifier checked (every one passed)
  double exhaustive_cpu_s_max = 0;
  double auction_messages_sum = 0;
  double improve_messages_sum = 0;       ///< the improve run's messages, first allocation included
  std::map<std::string, GapStats> gaps;  ///< by run key
  /// How far the search-free lower bound (delegation/verify/lower_bound.h) sits below the
  /// proven optimum, 100 (optimum - bound) / optimum, per proven instance.
  GapStats lower_bound_gaps;
  /// Messages of every category a run sent, summed over the proven instances, by run key.
  std::map<std::string, double> messages_sum;
};

void put(nlohmann::json& j, const std::string& prefix, const FamilyStats& f) {
  j[prefix + "instances"] = f.instances;
  j[prefix + "optimum_proven"] = f.optimum_proven;
  j[prefix + "not_allocated"] = f.not_allocated;
  j[prefix + "verified_answers"] = f.verified;
  j[prefix + "exhaustive_cpu_s_max"] = f.exhaustive_cpu_s_max;
  j[prefix + "auction_messages_mean"] =
      f.optimum_proven > 0 ? f.auction_messages_sum / f.optimum_proven : 0.0;
  for (const QualityRun& run : runs()) {
    const std::string k = prefix + run.key + "_gap_";
    if (!run.available) {
      j[k + "mean_pct"] = nullptr;
      continue;
    }
    const GapStats& g = f.gaps.at(run.key);
    j[k + "mean_pct"] = g.mean();
    j[k + "min_pct"] = g.min();
    const auto m = f.messages_sum.find(run.key);
    j[prefix + run.key + "_messages_mean"] =
        f.optimum_proven > 0 && m != f.messages_sum.end() ? m->second / f.optimum_proven : 0.0;
  }
  j[prefix + "auction_within_5pct_share"] = f.gaps.at("auction").within(5.0);
  // null where no optimum was proven (nothing to compare the bound with)
  j[prefix + "lower_bound_gap_mean_pct"] = f.lower_bound_gaps.gaps_pct.empty()
                                               ? nlohmann::json(nullptr)
                                               : nlohmann::json(f.lower_bound_gaps.mean());
  j[prefix + "improve_messages_ratio"] =
      f.auction_messages_sum > 0 ? f.improve_messages_sum / f.auction_messages_sum : 0.0;
}

/// The coalition TST of an MRTA instance: the split mapping's tree (mrta_scenario.h) with each
/// multi-skill task one coalition action "T<i>" covering its skills instead of a concurrent
/// node over one action per skill (exact for every instance: a robot may cover several skills).
tst::Tst coalition_tst(const mrta::MrtaInstance& in) {
  tst::Tst t;
  const tst::NodeId root = t.add_root(tst::NodeKind::kConcurrent, {}, "mission");
  std::vector<tst::NodeId> action(static_cast<std::size_t>(in.tasks) + 2, tst::kNoNode);
  for (int i = 1; i <= in.tasks; ++i) {
    const std::string place = "T" + std::to_string(i);
    const tst::NodeId a = t.add_action(root, "mrta-task", place);
    t.set_param(a, "from", tst::Param::of_text(place));
    t.set_param(a, "to", tst::Param::of_text(place));
    const std::vector<int> need = in.skills_of_task(i);
    if (need.size() == 1) {
      t.node(a).capabilities = {mrta::skill_capability(need[0])};
    } else {
      tst::Coalition c;
      for (int s : need) c.covers.push_back(mrta::skill_capability(s));
      t.node(a).coalition = c;
    }
    action[static_cast<std::size_t>(i)] = a;
  }
  for (auto [a, b] : in.precedence)
    t.add_tree_constraint(
        tst::TemporalConstraint::precedence(tst::TimeRef::te(action[static_cast<std::size_t>(a)]),
                                            tst::TimeRef::ts(action[static_cast<std::size_t>(b)])));
  return t;
}

/// The coalition family (issue 13): generated instances with multi-skill tasks and robots with
/// up to 3 skills, each allocated with coalition nodes (exhaustive: the optimum; auction: its
/// gap) and with the split mapping (exhaustive), whose optimum is worse where a robot would
/// cover two skills of one task alone.
void bench_coalitions(std::ostream& out, int instances, nlohmann::json& j) {
  const QualityRun exhaustive{"exhaustive", delegation::Strategy::kExhaustive, "marginal", 0.0,
                              true};
  // The auction under the default bid rule, and under each rule that prices coalition nodes;
  // then the trial rule with an improve budget of 10x the trial run's messages on the instance
  // (as the other families' improve_trial).
  const std::vector<QualityRun> auctions = {
      {"auction", delegation::Strategy::kAuction, "", 0.0, true},
      {"marginal", delegation::Strategy::kAuction, "marginal", 0.0, true},
      {"network", delegation::Strategy::kAuction, "network", 0.0, true},
      {"trial", delegation::Strategy::kAuction, "trial", 0.0, true},
      {"ordered", delegation::Strategy::kAuction, "ordered", 0.0, true},
      {"improve_trial", delegation::Strategy::kAuction, "trial", 10.0, true},
      // The ordered rule's two auction orders alone (its default runs both and keeps the
      // better answer: docs/delegation.md "Coalition nodes first").
      {"ordered_coalitions_first", delegation::Strategy::kAuction, "ordered", 0.0, true, false,
       delegation::CoalitionOrder::kCoalitionsFirst},
      {"ordered_tree_order", delegation::Strategy::kAuction, "ordered", 0.0, true, false,
       delegation::CoalitionOrder::kTreeOrder}};
  double cpu_max = 0;
  std::map<std::string, double> gap_sum, messages_sum, checks_sum, full_checks_sum;
  std::map<std::string, int> gaps, none;
  int proven = 0, split_worse = 0, verified = 0;
  for (int k = 0; k < instances; ++k) {
    mrta::MrtaGeneratorSpec spec;
    spec.tasks = 8;
    spec.robots = 3;
    spec.skills = 3;
    spec.precedence = 3;
    spec.multi_skill = 0.5;
    spec.seed = static_cast<std::uint64_t>(k + 1);
    const mrta::MrtaInstance inst = mrta::generate_mrta(spec);
    Instance split = load("coalition", spec.seed,
                          mrta::mrta_scenario(inst, "coalition-split", "bench").scenario);
    const tst::Tst coalition = coalition_tst(inst);
    // The same scenario with the coalition TST: what the verifier checks every answer against.
    Instance checked = load("coalition", spec.seed,
                            mrta::mrta_scenario(inst, "coalition-split", "bench").scenario);
    checked.scenario->tst = coalition;
    const auto verify = [&](const delegation::AllocationResult& a, const std::string& key) {
      const scenarios::Verification v = scenarios::check_allocation(*checked.scenario, a);
      if (!v.verdict.ok())
        throw std::runtime_error("bench quality: the verifier rejects the " + key +
                                 " answer on coalition seed " + std::to_string(spec.seed) + ": " +
                                 v.verdict.text);
      ++verified;
    };
    auto run = [&](const QualityRun& r, std::uint64_t auction_messages = 0) {
      return delegation::allocate_mission(coalition, split.team, split.ops,
                                          *split.scenario->cost_model,
                                          configure(split, r, 0, auction_messages));
    };
    const auto e = run(exhaustive);
    cpu_max = std::max(cpu_max, e.cpu_time_s);
    if (e.status != delegation::AllocationStatus::kAllocated) continue;
    ++proven;
    verify(e, "exhaustive");
    checks_sum["exhaustive"] += static_cast<double>(e.consistency_checks);
    full_checks_sum["exhaustive"] += static_cast<double>(e.full_checks);
    const double opt = static_cast<double>(e.makespan_ns);
    std::uint64_t trial_messages = 0;  // the improve budget's unit (auctions: trial before it)
    for (const QualityRun& r : auctions) {
      const auto a = run(r, trial_messages);
      if (r.key == "trial") trial_messages = messages(a);
      messages_sum[r.key] += static_cast<double>(messages(a));
      checks_sum[r.key] += static_cast<double>(a.consistency_checks);
      full_checks_sum[r.key] += static_cast<double>(a.full_checks);
      if (a.status != delegation::AllocationStatus::kAllocated) {
        ++none[r.key];
        continue;
      }
      verify(a, r.key);
      const double gap = opt > 0 ? 100.0 * (static_cast<double>(a.makespan_ns) - opt) / opt : 0.0;
      gap_sum[r.key] += gap;
      ++gaps[r.key];
    }
    const auto s = allocate(split, exhaustive);
    if (s.status != delegation::AllocationStatus::kAllocated || s.makespan_ns > e.makespan_ns)
      ++split_worse;
  }
  j["coalition_instances"] = instances;
  j["coalition_optimum_proven"] = proven;
  j["coalition_verified_answers"] = verified;  // every one passed (a rejected one stops the bench)
  j["coalition_exhaustive_cpu_s_max"] = cpu_max;
  // Consistency checks per proven instance, and those of them from scratch.
  for (const std::string key : {"exhaustive", "auction", "marginal", "network", "trial"}) {
    j["coalition_" + key + "_checks_mean"] =
        proven > 0 ? nlohmann::json(checks_sum[key] / proven) : nullptr;
    j["coalition_" + key + "_full_checks_mean"] =
        proven > 0 ? nlohmann::json(full_checks_sum[key] / proven) : nullptr;
  }
  for (const QualityRun& r : auctions) {
    const std::string key = "coalition_" + r.key;
    j[key + "_gap_mean_pct"] =
        gaps[r.key] > 0 ? nlohmann::json(gap_sum[r.key] / gaps[r.key]) : nullptr;
    j[key + "_not_allocated"] = none[r.key];
    j[key + "_messages_mean"] = proven > 0 ? nlohmann::json(messages_sum[r.key] / proven) : nullptr;
  }
  j["coalition_split_worse_share"] =
      proven > 0 ? nlohmann::json(static_cast<double>(split_worse) / proven) : nullptr;
  char line[256];
  std::snprintf(line, sizeof line,
                "coalition  %9d  %6d  %12.2f  split worse %.2f  exh_cpu_max_s %.3f\n", instances,
                proven, gaps["auction"] > 0 ? gap_sum["auction"] / gaps["auction"] : 0.0,
                proven > 0 ? static_cast<double>(split_worse) / proven : 0.0, cpu_max);
  out << line;
}

}  // namespace

nlohmann::json bench_quality(std::ostream& out, int mrta_instances) {
  if (mrta_instances < 1 || mrta_instances > 10000)
    throw InputError("--instances", "expected a number of instances in [1, 10000]");
  // The Table 1 families get a tenth as many seeds (at least one): they are larger.
  const int log_seeds = std::max(1, mrta_instances / 10);
  struct Family {
    std::string key;
    int count;
    std::function<nlohmann::json(std::uint64_t)> make;
    std::uint64_t max_checks;  ///< exhaustive's bound (0: none)
  };
  auto log = [](int boxes, int platforms) {
    return [boxes, platforms](std::uint64_t seed) {
      scenarios::LogisticsSpec spec;
      spec.boxes = boxes;
      spec.platforms = platforms;
      spec.seed = seed;
      spec.cost = "table";
      return scenarios::make_logistics_scenario(spec);
    };
  };
  const std::vector<Family> families = {
      {"mrta", mrta_instances,
       [](std::uint64_t seed) {
         mrta::MrtaGeneratorSpec spec;
         spec.tasks = 8;
         spec.robots = 3;
         spec.skills = 3;
         spec.precedence = 3;
         spec.multi_skill = 0.25;
         spec.one_skill_per_robot = true;
         spec.seed = seed;
         const mrta::MrtaMapping m =
             mrta::mrta_scenario(mrta::generate_mrta(spec), "mrta", "bench");
         TSTSIM_DEMAND(m.exact());  // one skill per robot: the split is exact
         return m.scenario;
       },
       0},
      {"log5_2p", log_seeds, log(5, 2), 200000},
      {"log5_4p", log_seeds, log(5, 4), 200000},
      {"log17_2p", log_seeds, log(17, 2), 20000},
      {"log17_4p", log_seeds, log(17, 4), 20000},
  };

  out << "allocation quality against the exhaustive optimum (table cost model, backjumping)\n";
  out << "family     instances  proven  auction_gap%  within5%  random_gap%  exh_cpu_max_s\n";
  nlohmann::json j;
  FamilyStats all;
  for (const QualityRun& run : runs()) all.gaps[run.key];
  char line[256];
  for (const Family& fam : families) {
    FamilyStats f;
    for (const QualityRun& run : runs()) f.gaps[run.key];
    for (int k = 0; k < fam.count; ++k) {
      const auto seed = static_cast<std::uint64_t>(k + 1);
      const Instance in = load(fam.key, seed, fam.make(seed));
      ++f.instances;
      const QualityRun exhaustive{"exhaustive", delegation::Strategy::kExhaustive, "marginal", 0.0,
                                  true};
      const auto e = allocate(in, exhaustive, fam.max_checks);
      f.exhaustive_cpu_s_max = std::max(f.exhaustive_cpu_s_max, e.cpu_time_s);
      if (e.status != delegation::AllocationStatus::kAllocated) continue;  // not proven
      ++f.optimum_proven;
      const double opt = static_cast<double>(e.makespan_ns);
      const scenarios::Optimality o = scenarios::optimality_of(*in.scenario, e, {});
      if (o.relaxation_bound_ns && opt > 0)
        f.lower_bound_gaps.gaps_pct.push_back(
            100.0 * (opt - static_cast<double>(*o.relaxation_bound_ns)) / opt);
      std::uint64_t auction_messages = 0;
      for (const QualityRun& run : runs()) {
        if (!run.available) continue;
        const auto r = allocate(in, run, 0, auction_messages);
        if (run.key == "auction") {
          auction_messages = messages(r);
          f.auction_messages_sum += static_cast<double>(auction_messages);
        }
        if (run.key == "improve") f.improve_messages_sum += static_cast<double>(messages(r));
        f.messages_sum[run.key] += static_cast<double>(messages(r));
        if (r.status != delegation::AllocationStatus::kAllocated) {
          ++f.not_allocated;
          continue;
        }
        const scenarios::Verification v = scenarios::check_allocation(*in.scenario, r);
        if (!v.verdict.ok())
          throw std::runtime_error("bench quality: the verifier rejects the " + run.key +
                                   " answer on " + fam.key + " seed " + std::to_string(seed) +
                                   ": " + v.verdict.text);
        ++f.verified;
        f.gaps[run.key].gaps_pct.push_back(
            opt > 0 ? 100.0 * (static_cast<double>(r.makespan_ns) - opt) / opt : 0.0);
      }
    }
    std::snprintf(line, sizeof line, "%-9s  %9d  %6d  %12.2f  %8.2f  %11.2f  %13.3f\n",
                  fam.key.c_str(), f.instances, f.optimum_proven, f.gaps["auction"].mean(),
                  f.gaps["auction"].within(5.0), f.gaps["random"].mean(), f.exhaustive_cpu_s_max);
    out << line;
    put(j, fam.key + "_", f);
    all.instances += f.instances;
    all.optimum_proven += f.optimum_proven;
    all.not_allocated += f.not_allocated;
    all.verified += f.verified;
    all.exhaustive_cpu_s_max = std::max(all.exhaustive_cpu_s_max, f.exhaustive_cpu_s_max);
    all.auction_messages_sum += f.auction_messages_sum;
    all.improve_messages_sum += f.improve_messages_sum;
    for (const auto& [key, m] : f.messages_sum) all.messages_sum[key] += m;
    all.lower_bound_gaps.gaps_pct.insert(all.lower_bound_gaps.gaps_pct.end(),
                                         f.lower_bound_gaps.gaps_pct.begin(),
                                         f.lower_bound_gaps.gaps_pct.end());
    for (auto& [key, g] : f.gaps)
      all.gaps[key].gaps_pct.insert(all.gaps[key].gaps_pct.end(), g.gaps_pct.begin(),
                                    g.gaps_pct.end());
  }
  std::snprintf(line, sizeof line, "%-9s  %9d  %6d  %12.2f  %8.2f  %11.2f  %13.3f\n", "all",
                all.instances, all.optimum_proven, all.gaps["auction"].mean(),
                all.gaps["auction"].within(5.0), all.gaps["random"].mean(),
                all.exhaustive_cpu_s_max);
  out << line;
  put(j, "", all);
  bench_coalitions(out, mrta_instances, j);
  out << "mean gap % over all proven instances by run:";
  for (const QualityRun& run : runs()) {
    std::snprintf(line, sizeof line, " %s %.2f", run.key.c_str(), all.gaps[run.key].mean());
    out << line;
  }
  out << "\n(improve: --improve messages=10x the auction's own messages on the instance)\n";
  return j;
}

nlohmann::json bench_quality(std::ostream& out) { return bench_quality(out, 50); }

}  // namespace tstsim::cli
