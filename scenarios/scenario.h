#pragma once
// A scenario: the whole input of a tstsim run — world (terrain, places), fleet (platform
// models and where they start), operators and their scripts, the network model, the cost
// model, the allocation settings, the TST, and the faults to inject. The format is documented in
// docs/scenario-format.md and docs/scenario.schema.json. Loading validates everything and
// throws tstsim::InputError with where = "<file>#<JSON pointer>".

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "delegation/allocator.h"
#include "des/network.h"
#include "des/time.h"
#include "scenarios/fault_kind.h"
#include "scenarios/report/mission_log_writer.h"
#include "scenarios/world_limits.h"
#include "tst/tst.h"
#include "vehicles/cost/cost_model.h"
#include "vehicles/cost/planned_path_cost_model.h"
#include "vehicles/cost/platform_model.h"
#include "world/heightmap.h"
#include "world/places.h"
#include "world/terrain.h"

namespace tstsim::scenarios {

/// An operator: the platforms it controls and its script (delegation's step type; a step
/// "add-constraint" is parsed against the scenario's TST).
struct OperatorEntry {
  std::string name;
  std::string place;                   ///< Where its ground station is (a place name), if any.
  std::vector<std::string> platforms;  ///< Platforms it controls at the start.
  std::vector<delegation::OperatorScriptStep> script;  ///< Applied to successive proposals.
};

/// One platform of the fleet.
struct FleetEntry {
  vehicles::PlatformModel model;
  bool available = true;  ///< False: busy with another mission (cannot be allocated).
};

/// A fault to inject during execution.
struct FaultSpec {
  std::int64_t time_ns = 0;            ///< Mission time of the fault (ns).
  FaultKind kind = FaultKind::kCrash;  ///< One of kFaultKinds (fault_kind.h).
  std::string target;                  ///< Platform, pair "P1-P2", or "*" (FaultTarget).
  std::int64_t duration_ns =
      0;                ///< For the kinds that last (FaultKindInfo::lasts; 0 = until the end).
  double factor = 1.0;  ///< slowed: speed factor; message-loss: probability;
                        ///< gust: wind speed (m/s).
};

/// Settings of the allocation stage.
struct AllocationSettings {
  /// auction | random | exhaustive in the file (delegation::to_string / strategy_from_string).
  delegation::Strategy strategy = delegation::Strategy::kAuction;
  std::string backtracking = "backjump";  ///< backjump | chronological
  /// marginal | makespan | scarce | network | trial | ordered (bid_rules.h; ordered by default)
  std::string bid = "ordered";
  std::string improve;     ///< --improve budget text (empty: none; improve.h)
  bool lookahead = false;  ///< look-ahead bids for sub-TSTs (--lookahead)
};

/// How a repair re-allocates what is left (`execution.repair`).
enum class RepairMode {
  /// Every node not started is re-allocated among the platforms in radio contact, as a new
  /// search over the remaining problem (done and running nodes pinned). The default.
  kFromScratch,
  /// The allocation stays where it still holds: nodes not started keep their platform when it
  /// is alive and in contact (their times are re-planned); only the failed node and the nodes
  /// of lost platforms are auctioned. When that finds no allocation, from-scratch is run.
  kInPlace,
};

/// "from-scratch" / "in-place".
[[nodiscard]] const char* to_string(RepairMode m);

/// Settings of the execution stage.
struct ExecutionSettings {
  double pose_rate_hz = 10.0;     ///< Pose samples per second in mission.jsonl.
  double physics_step_s = 0.002;  ///< ODE step (s).
  double wind_mps = 0.0;          ///< Constant wind speed (m/s), blowing toward +x.
  RepairMode repair = RepairMode::kFromScratch;
  LogLevel log_level = LogLevel::kFull;  ///< How much of mission.jsonl a run writes.
};

/// A loaded scenario. Pinned in memory (the cost model refers to the terrain and the places),
/// so it is handed out as a unique_ptr.
struct Scenario {
  Scenario() = default;
  Scenario(const Scenario&) = delete;
  Scenario& operator=(const Scenario&) = delete;

  std::string name;
  std::string description;
  std::string path;  ///< File it was loaded from ("" if built in memory).
  std::uint64_t seed = 1;

  // World. terrain is null for abstract (table cost model) scenarios without a heightmap.
  std::string heightmap_path;  ///< Absolute or relative to the working directory.
  world::HeightmapSpec heightmap_spec;
  double voxel_m = 4.0;
  WorldLimits limits;  ///< world.limits: bounds on what the world may ask to build.
  std::unique_ptr<world::Terrain> terrain;
  vehicles::PlannedPathCostOptions planner;  ///< OMPL settings of the physics cost model.
  world::Places places;

  std::vector<FleetEntry> fleet;
  std::vector<OperatorEntry> operators;
  std::string mission_operator;  ///< The operator that invokes AllocateTST.
  des::LinkModel link;
  std::string cost_model_kind = "physics";  ///< physics | table
  std::unique_ptr<vehicles::CostModel> cost_model;
  AllocationSettings allocation;
  ExecutionSettings execution;
  tst::Tst tst;
  std::vector<FaultSpec> faults;

  /// The platform model called `name`, or nullptr.
  [[nodiscard]] const FleetEntry* find_platform(const std::string& name) const;
  /// The operator called `name`, or nullptr.
  [[nodiscard]] const OperatorEntry* find_operator(const std::string& name) const;
};

/// What to build when loading.
struct LoadOptions {
  /// Build the terrain OcTree and the cost model (false: parse and validate only, fast).
  bool build_world = true;
  /// Check that referenced files (heightmap, octree) exist.
  bool check_files = true;
};

/// True when a JSON document looks like a scenario (it has a "fleet" key) rather than a TST.
[[nodiscard]] bool is_scenario_json(const nlohmann::json& j);

/// Load and validate a scenario file. Relative paths inside it are relative to its folder.
[[nodiscard]] std::unique_ptr<Scenario> load_scenario(const std::string& path,
                                                      const LoadOptions& options = {});
/// Same from an already parsed document; `where` prefixes error locations ("file.json#"),
/// `base_dir` resolves relative paths.
[[nodiscard]] std::unique_ptr<Scenario> scenario_from_json(const nlohmann::json& j,
                                                           const std::string& where,
                                                           const std::string& base_dir,
                                                           const LoadOptions& options = {});

/// Read a JSON file; syntax errors are InputErrors at "<file>:<line>:<column>".
[[nodiscard]] nlohmann::json read_json_file(const std::string& path);

/// Write `text` to `path` atomically (a temporary file renamed over it), so a failure never
/// leaves a half-written output under the final name. Throws InputError on I/O failure.
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace tstsim::scenarios
