#include "world/leg_cache.h"

#include <cmath>

#include "common/error.h"
#include "world/terrain.h"

namespace tstsim::world {
namespace {

bool same(const PlannerOptions& a, const PlannerOptions& b) {
  return a.clearance_m == b.clearance_m && a.min_altitude_m == b.min_altitude_m &&
         a.max_altitude_m == b.max_altitude_m && a.margin_xy_m == b.margin_xy_m &&
         a.seed == b.seed && a.max_iterations == b.max_iterations &&
         a.simplify_rounds == b.simplify_rounds && a.range_m == b.range_m &&
         a.roadmap_nodes == b.roadmap_nodes && a.roadmap_k == b.roadmap_k;
}

std::int64_t quantize(double v) { return std::llround(v * 100.0); }

}  // namespace

LegCache::LegCache(const Terrain& terrain) : terrain_(terrain) {}
LegCache::~LegCache() = default;

std::size_t LegCache::KeyHash::operator()(const Key& k) const noexcept {
  std::uint64_t h = static_cast<std::uint64_t>(k.profile) * 0x9e3779b97f4a7c15ULL;
  for (std::int64_t v : k.q) {
    h ^= static_cast<std::uint64_t>(v) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
  }
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  return static_cast<std::size_t>(h);
}

int LegCache::profile(const PlannerOptions& options) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < profiles_.size(); ++i) {
    if (same(profiles_[i].options, options)) return static_cast<int>(i);
  }
  profiles_.push_back({options, std::make_unique<PathPlanner>(terrain_, options)});
  return static_cast<int>(profiles_.size() - 1);
}

const PathPlanner& LegCache::planner(int profile) const {
  std::lock_guard<std::mutex> lock(mutex_);
  TSTSIM_DEMAND(profile >= 0 && static_cast<std::size_t>(profile) < profiles_.size());
  return *profiles_[profile].planner;
}

const FlightPath& LegCache::leg(int profile, const Vec3& from, const Vec3& to) const {
  const Key key{profile,
                {quantize(from.x), quantize(from.y), quantize(from.z), quantize(to.x),
                 quantize(to.y), quantize(to.z)}};
  const PathPlanner* planner = nullptr;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    TSTSIM_DEMAND(profile >= 0 && static_cast<std::size_t>(profile) < profiles_.size());
    if (auto it = legs_.find(key); it != legs_.end()) {
      ++hits_;
      return *it->second;
    }
    ++misses_;
    planner = profiles_[profile].planner.get();
  }
  // Plan outside the lock; the planner is deterministic, so a concurrent duplicate plans the
  // same path and the first one stored wins.
  auto path = std::make_unique<FlightPath>(planner->plan(from, to));
  std::lock_guard<std::mutex> lock(mutex_);
  auto [it, inserted] = legs_.try_emplace(key, std::move(path));
  return *it->second;
}

std::size_t LegCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return legs_.size();
}
std::uint64_t LegCache::hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}
std::uint64_t LegCache::misses() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return misses_;
}

}  // namespace tstsim::world
