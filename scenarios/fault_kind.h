#pragma once
// The fault kinds in one table: each kind's name in scenario files, what its target names, which
// factor it takes and whether it lasts. The scenario parser (scenario.cpp: parse_fault), its
// target checks (scenario_rules.cpp), the executor's injection (scenarios/execution/faults.cpp,
// a switch over FaultKind) read it; the schema (docs/scenario.schema.json) and the docs page
// (docs/scenario-format.md, "Fault kinds") are checked against it by
// tests/scenarios/execution/fault_kind_test.cpp. Strings only at the file boundary: inside the
// program a fault kind is a FaultKind. A new fault kind starts here (ARCHITECTURE.md, "Where a
// new piece goes").

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace tstsim::scenarios {

/// A kind of fault injected during execution.
enum class FaultKind { kCrash, kSlowed, kGust, kRadioLoss, kPartition, kMessageLoss };

/// What a fault's `target` names.
enum class FaultTarget {
  kPlatform,  ///< one platform of the team
  kPair,      ///< "A-B": two different platforms of the team
  kLinks,     ///< "*", a platform or an operator: the links it takes part in
  kEveryone,  ///< no target (or "*"): it hits everyone
};

/// Which `factor` a fault takes.
enum class FaultFactor {
  kNone,         ///< none (a factor is refused)
  kSpeedFactor,  ///< the speed factor, (0, 1]
  kWindSpeed,    ///< the wind speed, m/s, within ±100
  kProbability,  ///< the loss probability, [0, 1]
};

/// One fault kind: its name in scenario files and the fields it reads.
struct FaultKindInfo {
  FaultKind kind;
  std::string_view name;
  FaultTarget target;
  FaultFactor factor;
  bool lasts;  ///< `duration` bounds it (0 = until the end); otherwise it is ignored
};

/// Every fault kind, in the order error messages and the docs list them.
inline constexpr std::array<FaultKindInfo, 6> kFaultKinds = {{
    {FaultKind::kCrash, "crash", FaultTarget::kPlatform, FaultFactor::kNone, false},
    {FaultKind::kSlowed, "slowed", FaultTarget::kPlatform, FaultFactor::kSpeedFactor, false},
    {FaultKind::kGust, "gust", FaultTarget::kEveryone, FaultFactor::kWindSpeed, true},
    {FaultKind::kRadioLoss, "radio-loss", FaultTarget::kPlatform, FaultFactor::kNone, true},
    {FaultKind::kPartition, "partition", FaultTarget::kPair, FaultFactor::kNone, true},
    {FaultKind::kMessageLoss, "message-loss", FaultTarget::kLinks, FaultFactor::kProbability, true},
}};

/// The table's entry of `k`.
[[nodiscard]] const FaultKindInfo& info(FaultKind k);

/// The name of `k` in scenario files and the mission log ("radio-loss").
[[nodiscard]] std::string_view to_string(FaultKind k);

/// The kind named `name`, or nullopt when there is none of that name.
[[nodiscard]] std::optional<FaultKind> fault_kind_from_string(std::string_view name);

/// The names of the kinds, in table order, joined by ", "; with `with_factor` only the kinds
/// that take a factor.
[[nodiscard]] std::string fault_kind_names(bool with_factor = false);

}  // namespace tstsim::scenarios
