#pragma once
// A cache of planned flight legs, so an allocation that asks thousands of times plans each leg
// once. Keyed by planner profile (one per distinct PlannerOptions, i.e. per platform type) and
// the two endpoints quantized to 1 cm. Thread-safe; planning happens outside the lock.

#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "world/path_planner.h"

namespace tstsim::world {

class Terrain;

class LegCache {
 public:
  /// The terrain must outlive the cache.
  explicit LegCache(const Terrain& terrain);
  ~LegCache();
  LegCache(const LegCache&) = delete;
  LegCache& operator=(const LegCache&) = delete;

  /// Id of the planner for these options (created on first use; equal options share one).
  [[nodiscard]] int profile(const PlannerOptions& options) const;
  /// The planner behind a profile id.
  [[nodiscard]] const PathPlanner& planner(int profile) const;
  /// The leg from `from` to `to` under `profile`: planned on the first ask, then cached. The
  /// reference stays valid for the cache's lifetime.
  [[nodiscard]] const FlightPath& leg(int profile, const Vec3& from, const Vec3& to) const;

  [[nodiscard]] std::size_t size() const;      ///< Legs stored.
  [[nodiscard]] std::uint64_t hits() const;    ///< Lookups answered from the cache.
  [[nodiscard]] std::uint64_t misses() const;  ///< Lookups that planned.

 private:
  struct Key {
    int profile;
    std::int64_t q[6];
    friend bool operator==(const Key&, const Key&) = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const noexcept;
  };
  struct Profile {
    PlannerOptions options;
    std::unique_ptr<PathPlanner> planner;
  };
  const Terrain& terrain_;
  mutable std::mutex mutex_;
  // Logically const: a lookup that plans only fills the cache (guarded by mutex_).
  mutable std::vector<Profile> profiles_;
  mutable std::unordered_map<Key, std::unique_ptr<FlightPath>, KeyHash> legs_;
  mutable std::uint64_t hits_ = 0;
  mutable std::uint64_t misses_ = 0;
};

}  // namespace tstsim::world
