#pragma once
// mission.jsonl (docs/mission-log.md): a writer with deterministic formatting (keys in the
// order given, floating-point numbers at a fixed number of decimals, trailing zeros trimmed) so
// the same run gives the same bytes. The one reader of its lines is common/mission_log_lines.h.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tstsim::scenarios {

/// `j` as one line of JSON: object keys in their (insertion) order, doubles printed with
/// `decimals` digits after the point (trailing zeros and a trailing point removed; -0 -> 0),
/// integers exactly, strings escaped as nlohmann::json does. Non-finite numbers become null.
[[nodiscard]] std::string dump_fixed(const nlohmann::ordered_json& j, int decimals = 6);

/// Collects log lines in memory; text() returns them sorted by `t_ns` (stable: lines of equal
/// time keep the order they were written in), so producers may log a little out of order
/// (e.g. protocol messages of a re-allocation that ran ahead of the physics).
class MissionLogWriter final {
 public:
  MissionLogWriter() = default;
  /// A generic line: `t_ns`, `type`, then the fields of `fields` in their order.
  void line(std::int64_t t_ns, const std::string& type, const nlohmann::ordered_json& fields,
            int decimals = 6);
  /// A `pose` line (the hot path: formatted by hand; positions mm, quaternions 1e-6).
  void pose(std::int64_t t_ns, const std::string& platform, const double pos[3],
            const double quat[4], const double vel[3], double rotor_rad, const std::string& node);
  /// A `carrier_pose` line.
  void carrier_pose(std::int64_t t_ns, const std::string& carrier, const double pos[3],
                    const double quat[4], const std::string& attached_to);

  /// The whole log, lines in time order.
  [[nodiscard]] std::string text() const;
  [[nodiscard]] std::size_t line_count() const noexcept { return entries_.size(); }
  /// Largest `t_ns` written so far (0 when empty).
  [[nodiscard]] std::int64_t max_t_ns() const noexcept { return max_t_; }
  /// Lines written so far by type (for tests and the summary).
  [[nodiscard]] std::size_t count(const std::string& type) const;

 private:
  void begin(std::int64_t t_ns, const char* type);
  void end();
  struct Entry {
    std::int64_t t_ns;
    std::string text;
  };
  std::vector<Entry> entries_;
  std::string text_;  // line being built
  std::int64_t t_ = 0;
  std::int64_t max_t_ = 0;
  std::vector<std::pair<std::string, std::size_t>> counts_;
};

}  // namespace tstsim::scenarios
