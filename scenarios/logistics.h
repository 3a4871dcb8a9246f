#pragma once
// Generator of LogK-nP scenarios shaped like the paper's case study (§6): K relief boxes, n
// platforms. Boxes come in carrier groups of four — load the carrier concurrently, fly the
// carrier, unload and deliver concurrently — and the remaining boxes (K mod 4, at least one) are
// delivered directly from the depot. The root is concurrent over the groups and the direct
// deliveries, so Log5 has 14 nodes and Log17 50, the paper's sizes.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace tstsim::scenarios {

struct LogisticsSpec {
  int boxes = 5;           ///< K >= 1.
  int platforms = 2;       ///< n >= 1; P1 (and every second platform after it) can fly a carrier.
  std::uint64_t seed = 1;  ///< Places and capabilities are drawn from this seed.
  /// "physics": places on the case-study terrain (heightmap given by `heightmap`, relative to
  /// the output file); "table": an abstract instance with a table cost model computed from
  /// straight-line distances (no terrain).
  std::string cost = "table";
  std::string heightmap = "case-study-terrain.png";
  double world_size_m = 4000.0;  ///< Side of the square area places are drawn in (m).
};

/// Number of TST nodes a LogK scenario has: 1 + 12 * (K / 4) + max(K mod 4, K / 4 ? 0 : 1) ...
/// exactly: groups g = K / 4 (when K >= 5, else 0 when K < 4), direct d = K - 4 g.
[[nodiscard]] int logistics_node_count(int boxes);

/// The scenario document (validated by scenario_from_json). Throws InputError on bad specs.
[[nodiscard]] nlohmann::json make_logistics_scenario(const LogisticsSpec& spec);

}  // namespace tstsim::scenarios
