#include "vehicles/cost/cost_model.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/error.h"

namespace tstsim::vehicles {

const char* to_string(EstimateStatus s) {
  switch (s) {
    case EstimateStatus::kOk:
      return "ok";
    case EstimateStatus::kIncapable:
      return "incapable";
    case EstimateStatus::kUnknownPlace:
      return "unknown-place";
    case EstimateStatus::kNoPath:
      return "no-path";
    case EstimateStatus::kOverPayload:
      return "over-payload";
    case EstimateStatus::kBadState:
      return "bad-state";
    case EstimateStatus::kOutOfEnergy:
      return "out-of-energy";
    case EstimateStatus::kUnknownAction:
      return "unknown-action";
  }
  return "?";
}

TravelEstimate CostModel::return_home(const PlatformModel& model, const PlatformState& from) const {
  if (!model.home_place) {
    TravelEstimate t;
    t.after = from;
    return t;
  }
  TravelEstimate t = travel(model, from, *model.home_place);
  if (t.status != EstimateStatus::kOk) return t;
  if (t.after.airborne) {
    t.duration_ns += seconds_to_ns_ceil(model.landing_s);
    t.energy_j += model.power_hover_w * model.landing_s;
    t.after.airborne = false;
  }
  return t;
}

std::vector<TravelClosureEntry> CostModel::travel_closure(const std::vector<PlatformModel>&) const {
  return {};
}

std::optional<std::string> CostModel::unreachable_reason(const PlatformModel& model,
                                                         const PlatformState& from,
                                                         const std::string& place) const {
  const TravelEstimate t = travel(model, from, place);
  if (t.status == EstimateStatus::kOk) return std::nullopt;
  return std::string(to_string(t.status));
}

ActionEstimate PlatformCosts::estimate(const PlatformState& before, std::size_t request) {
  TSTSIM_DEMAND(request < requests_.size());
  return cost_.estimate(model_, before, requests_[request]);
}

TravelEstimate PlatformCosts::return_home(const PlatformState& from) {
  return cost_.return_home(model_, from);
}

std::unique_ptr<PlatformCosts> CostModel::for_platform(
    const PlatformModel& model, const std::vector<ActionRequest>& requests) const {
  return std::make_unique<PlatformCosts>(*this, model, requests);
}

std::int64_t seconds_to_ns_ceil(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0 || seconds > 9.2e9) {
    throw std::overflow_error("duration out of range: " + std::to_string(seconds) + " s");
  }
  return static_cast<std::int64_t>(std::ceil(seconds * 1e9 - 1e-3));
}

}  // namespace tstsim::vehicles
