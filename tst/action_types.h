#pragma once
// The action types of the logistics domain in one table: each type's name and the capabilities
// a platform needs to be allocated a node of that type (unless the node lists its own). The TST
// model (tst.h: default_capabilities) and the cost side (vehicles/cost/action_models.h:
// required_capabilities) both read it. A new action type starts here; ARCHITECTURE.md, "Where a
// new piece goes", lists the other places.

#include <array>
#include <cstddef>
#include <string_view>

namespace tstsim::tst {

/// The names of the action types, for code that names one (the cost models, the synthetic
/// mission log); kActionTypes below is built from them.
namespace action {
inline constexpr std::string_view kFlyTo = "fly-to";
inline constexpr std::string_view kScanArea = "scan-area";
inline constexpr std::string_view kLoadBox = "load-box";
inline constexpr std::string_view kFlyCarrier = "fly-carrier";
inline constexpr std::string_view kUnloadDeliver = "unload-deliver";
inline constexpr std::string_view kDeliverBox = "deliver-box";
}  // namespace action

/// One action type: its name in TST files and the capabilities it needs by default, in order
/// (empty entries unused).
struct ActionType {
  std::string_view name;
  std::array<std::string_view, 2> capabilities;
};

/// Every action type the domain knows.
inline constexpr std::array<ActionType, 6> kActionTypes = {{
    {action::kFlyTo, {"fly", ""}},
    {action::kScanArea, {"fly", "scan"}},
    {action::kLoadBox, {"fly", "carry-box"}},
    {action::kFlyCarrier, {"fly", "fly-carrier"}},
    {action::kUnloadDeliver, {"fly", "carry-box"}},
    {action::kDeliverBox, {"fly", "carry-box"}},
}};

/// The action type named `name`, or nullptr when the domain has none of that name.
[[nodiscard]] constexpr const ActionType* find_action_type(std::string_view name) {
  for (const ActionType& a : kActionTypes)
    if (a.name == name) return &a;
  return nullptr;
}

/// Whether the domain has an action type named `name`. With default_capability, for constant
/// expressions: index loops, no pointer tests (GCC's UBSan rejects those in constexpr).
[[nodiscard]] constexpr bool is_action_type(std::string_view name) {
  for (std::size_t i = 0; i < kActionTypes.size(); ++i)
    if (kActionTypes[i].name == name) return true;
  return false;
}

/// Default capability `k` of action type `name` ("" when it has none there, or no such type).
[[nodiscard]] constexpr std::string_view default_capability(std::string_view name, std::size_t k) {
  for (std::size_t i = 0; i < kActionTypes.size(); ++i)
    if (kActionTypes[i].name == name)
      return k < kActionTypes[i].capabilities.size() ? kActionTypes[i].capabilities[k]
                                                     : std::string_view();
  return {};
}

}  // namespace tstsim::tst
