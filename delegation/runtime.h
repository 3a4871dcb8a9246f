#pragma once
// The runtime of one allocation: the agents, the des::ReliableTransport session that carries
// their messages over des::Network, the request queue and the simulator loop agents wait in.
// It only routes deliveries and counts statistics no agent reads; its instrumentation (the
// consistency-check hook) reads the stores for tests. Internal to delegation/.

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "delegation/allocator.h"
#include "delegation/problem.h"
#include "delegation/protocol.h"
#include "des/network.h"
#include "des/reliable_transport.h"
#include "des/simulator.h"
#include "vehicles/cost/cost_model.h"

namespace tstsim::delegation::detail {

/// Counted by the runtime for the report; no agent reads them.
struct Stats {
  std::uint64_t backtracks = 0, backjumps = 0, skipped = 0, checks = 0, full_checks = 0,
                restored_checks = 0, replaced_implied = 0, replaced_not_implied = 0;
  std::uint64_t prerefused = 0;    ///< positions refused by precedence, without a check
  std::uint64_t quick_trials = 0;  ///< trial positions decided without their walk (quick_trial)
  std::uint64_t lookahead_groups = 0, lookahead_taken = 0;  ///< sub-TSTs priced / group taken
};

/// Check ids skipped when a search step's token may be stale (a contractor that did not answer
/// may have used ids past it) and between rounds after an abandoned one, so that no check id
/// is ever used twice in a run.
inline constexpr std::uint32_t kCheckIdGap = 1U << 16;

class RpcAgent;
class PlatformAgent;
class OperatorAgent;

/// Routes deliveries between agents and the network; runs the simulator while agents wait.
class Runtime {
 public:
  Runtime(des::Simulator& sim, des::Network& net, const Problem& pb,
          const vehicles::CostModel& cost, const AllocationConfig& cfg,
          const std::vector<TeamMember>& team, const std::vector<OperatorSpec>& ops,
          int mission_operator);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  /// Runs the protocol until the mission operator is done.
  void run(std::vector<int> team);

  /// Sends one agent message; returns the transport's sequence number (-1: bare, delivered as
  /// sent) or nullopt when nothing was sent (the transport at `from` gave up on `to`).
  std::optional<std::int64_t> send(int from, int to, const wire::Msg& m);
  /// Whether `from`'s transport has the framed message `seq` to `to` acknowledged.
  [[nodiscard]] bool acknowledged(int from, int to, std::int64_t seq) const;
  /// `local` awaits something from `peer` (+1) or no longer (-1): the transport probes it.
  void watch(int local, int peer, int delta);
  /// `local` ignores `peer` from now on (see des::ReliableTransport::shun).
  void shun(int local, int peer);
  /// Whether some link between agents can lose, duplicate or reorder messages.
  [[nodiscard]] bool lossy() const { return lossy_; }
  [[nodiscard]] const des::ReliableStats& transport_stats() const { return transport_->stats(); }
  void enqueue(int to, int from, wire::Msg&& m) { requests_.push_back({to, from, std::move(m)}); }
  /// Queued to run next, once the current handler has returned (an agent's request to itself).
  void enqueue_next(int to, int from, wire::Msg&& m) {
    requests_.push_front({to, from, std::move(m)});
  }
  /// Runs queued requests and simulator events until `done()`. `outermost`: also stops between
  /// two queued requests (the run is over: what is left of it is not run).
  void wait_until(const std::function<bool()>& done, bool outermost = false);
  /// Called by the initiator when a check ends (instrumentation).
  void observe_check(const wire::Token& view, bool consistent);

  des::Simulator& sim;
  const Problem& pb;
  const vehicles::CostModel& cost;
  const AllocationConfig& cfg;
  Stats stats;
  /// AllocationConfig::audit_prerefusals: the check about to end was of a position the
  /// precedence rule refuses (reported to on_check, then cleared).
  bool audit_prerefused = false;
  std::vector<std::string> trace;
  std::map<std::uint64_t, std::string> performative_of;  // network message id -> name (traced)
  std::vector<std::unique_ptr<PlatformAgent>> platforms;
  std::vector<std::unique_ptr<OperatorAgent>> operators;
  int mission_operator = 0;  ///< agent id
  int hop_bound = 0;
  ImproveClock improve;  ///< --improve: what was spent since the first proposal
  [[nodiscard]] std::uint64_t messages_sent() const { return net_.totals().sent_messages; }
  std::vector<std::uint32_t> cap_mask;  // per platform: capability bit set (instrumentation-free)

  [[nodiscard]] RpcAgent& agent(int id);
  [[nodiscard]] int num_platforms() const { return static_cast<int>(platforms.size()); }
  [[nodiscard]] const std::string& agent_name(int id);

 private:
  struct Request {
    int to, from;
    wire::Msg msg;
  };
  des::Network& net_;
  std::vector<des::EndpointId> endpoint_;  // by agent id
  std::map<des::EndpointId, int> agent_of_;
  std::deque<Request> requests_;
  std::unique_ptr<des::ReliableTransport> transport_;
  bool lossy_ = false;
};

}  // namespace tstsim::delegation::detail
