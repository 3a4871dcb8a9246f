#pragma once
// mission.jsonl (docs/mission-log.md): a writer with deterministic formatting (keys in the
// order given, floating-point numbers at a fixed number of decimals, trailing zeros trimmed) so
// the same run gives the same bytes. The one reader of its lines is common/mission_log_lines.h.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace tstsim::scenarios {

/// How much of the mission log a run keeps (`execution.log_level`, `tstsim run --log-level`).
enum class LogLevel {
  kFull,    ///< every line, pose and carrier_pose samples included (the default)
  kEvents,  ///< every line except the `pose` and `carrier_pose` samples
  kNone,    ///< no mission.jsonl at all (the events are still kept in memory for the summary)
};
/// "full", "events" or "none".
[[nodiscard]] const char* to_string(LogLevel level) noexcept;
/// The level named `text` ("full", "events", "none"); nullopt for anything else.
[[nodiscard]] std::optional<LogLevel> parse_log_level(std::string_view text) noexcept;

/// `j` as one line of JSON: object keys in their (insertion) order, doubles printed with
/// `decimals` digits after the point (trailing zeros and a trailing point removed; -0 -> 0),
/// integers exactly, strings escaped as nlohmann::json does. Non-finite numbers become null.
[[nodiscard]] std::string dump_fixed(const nlohmann::ordered_json& j, int decimals = 6);

/// Collects log lines in memory; text() returns them sorted by `t_ns` (stable: lines of equal
/// time keep the order they were written in), so producers may log a little out of order
/// (e.g. protocol messages of a re-allocation that ran ahead of the physics).
/// The lines live in one buffer (no allocation per line); pose samples are dropped at once below
/// LogLevel::kFull.
class MissionLogWriter final {
 public:
  MissionLogWriter() = default;
  /// A writer keeping the lines `level` asks for (kEvents and kNone keep no pose samples).
  explicit MissionLogWriter(LogLevel level) : samples_(level == LogLevel::kFull) {}
  /// A generic line: `t_ns`, `type`, then the fields of `fields` in their order.
  void line(std::int64_t t_ns, const std::string& type, const nlohmann::ordered_json& fields,
            int decimals = 6);
  /// A `pose` line (the hot path: formatted by hand; positions mm, quaternions 1e-6). Nothing
  /// when the writer keeps no samples.
  void pose(std::int64_t t_ns, const std::string& platform, const double pos[3],
            const double quat[4], const double vel[3], double rotor_rad, const std::string& node);
  /// A `carrier_pose` line (nothing when the writer keeps no samples).
  void carrier_pose(std::int64_t t_ns, const std::string& carrier, const double pos[3],
                    const double quat[4], const std::string& attached_to);

  /// The whole log, lines in time order.
  [[nodiscard]] std::string text() const { return text(true); }
  /// The log in time order, without the `pose`/`carrier_pose` samples when `with_samples` is
  /// false (what a LogLevel::kEvents writer gives; `mission_text` reads no samples).
  [[nodiscard]] std::string text(bool with_samples) const;
  /// Whether pose samples are kept (LogLevel::kFull).
  [[nodiscard]] bool keeps_samples() const noexcept { return samples_; }
  [[nodiscard]] std::size_t line_count() const noexcept { return entries_.size(); }
  /// Largest `t_ns` written so far (0 when empty).
  [[nodiscard]] std::int64_t max_t_ns() const noexcept { return max_t_; }
  /// Lines written so far by type (for tests and the summary).
  [[nodiscard]] std::size_t count(const std::string& type) const;

 private:
  void begin(std::int64_t t_ns, const char* type, bool sample);
  void end();
  struct Entry {
    std::int64_t t_ns;
    std::size_t offset;  // into buf_
    std::size_t size;
    bool sample;  // a pose or carrier_pose line
  };
  std::vector<Entry> entries_;
  std::string buf_;        // every line, in the order written; the last one may be being built
  std::size_t start_ = 0;  // offset of the line being built
  bool sample_ = false;
  bool samples_ = true;
  std::int64_t t_ = 0;
  std::int64_t max_t_ = 0;
  std::vector<std::pair<std::string, std::size_t>> counts_;
};

}  // namespace tstsim::scenarios
