#include "scenarios/fault_kind.h"

#include "common/error.h"

namespace tstsim::scenarios {

const FaultKindInfo& info(FaultKind k) {
  for (const FaultKindInfo& f : kFaultKinds)
    if (f.kind == k) return f;
  TSTSIM_DEMAND_MSG(false, "every FaultKind has a row in kFaultKinds");
  return kFaultKinds.front();
}

std::string_view to_string(FaultKind k) { return info(k).name; }

std::optional<FaultKind> fault_kind_from_string(std::string_view name) {
  for (const FaultKindInfo& f : kFaultKinds)
    if (f.name == name) return f.kind;
  return std::nullopt;
}

std::string fault_kind_names(bool with_factor) {
  std::string out;
  for (const FaultKindInfo& f : kFaultKinds) {
    if (with_factor && f.factor == FaultFactor::kNone) continue;
    if (!out.empty()) out += ", ";
    out += f.name;
  }
  return out;
}

}  // namespace tstsim::scenarios
