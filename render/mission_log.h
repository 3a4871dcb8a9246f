#pragma once
// Reader of mission.jsonl (docs/mission-log.md) into a Timeline the renderer can sample at any
// time: poses interpolated linearly (positions) and by slerp (attitudes), box custody, node
// starts/ends, HUD events. Reads state only.

#include <cstdint>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "common/mission_log_lines.h"

namespace tstsim::render {

/// Terrain reference of the header, read as world::Heightmap does (docs/world.md): metres =
/// height_offset + raw pixel value * height_scale; the top image row is the northern edge.
struct TerrainRef {
  std::string heightmap;          ///< Path as resolved against the log's folder ("" = flat ground).
  double metres_per_pixel = 4.0;  ///< Sample spacing (m).
  double height_scale = 0.01;     ///< Metres per raw pixel unit.
  double height_offset = 0.0;     ///< Metres of raw value 0 (optional field).
  Eigen::Vector2d origin{0.0, 0.0};  ///< World position of the lower-left pixel (m).
};

struct PlaceInfo {
  std::string name;
  std::string kind;  ///< depot, carrier, survivor, operator, start, other.
  Eigen::Vector3d pos{0.0, 0.0, 0.0};
};

struct AreaInfo {
  std::string name;
  std::vector<Eigen::Vector2d> polygon;  ///< World x, y (m).
};

struct PlatformInfo {
  std::string name;
  std::string operator_name;
  std::vector<std::string> capabilities;
  Eigen::Vector3f color{0.8f, 0.8f, 0.8f};  ///< Linear RGB in 0..1.
};

struct CarrierInfo {
  std::string name;
  int slots = 0;
};

/// The `header` line.
struct LogHeader {
  std::string format;
  std::string scenario;
  std::uint64_t seed = 0;
  TerrainRef terrain;
  std::vector<PlaceInfo> places;
  std::vector<AreaInfo> areas;
  std::vector<PlatformInfo> platforms;
  std::vector<std::string> boxes;
  std::vector<CarrierInfo> carriers;
  double pose_rate_hz = 10.0;
};

/// One `pose` line (or an interpolated pose).
struct PoseSample {
  std::int64_t t_ns = 0;
  Eigen::Vector3d pos{0.0, 0.0, 0.0};                       ///< World position (m).
  Eigen::Quaterniond quat{Eigen::Quaterniond::Identity()};  ///< Body to world attitude.
  Eigen::Vector3d vel{0.0, 0.0, 0.0};                       ///< m/s.
  double rotor = 0.0;                                       ///< Main rotor angle (rad).
  std::string node;                                         ///< Current node ("" = none).
};

/// One `carrier_pose` line (or an interpolated one).
struct CarrierSample {
  std::int64_t t_ns = 0;
  Eigen::Vector3d pos{0.0, 0.0, 0.0};
  Eigen::Quaterniond quat{Eigen::Quaterniond::Identity()};
  std::string attached_to;  ///< Platform name, "" when on its own.
};

/// One `custody` line: where a box is from t_ns on.
struct CustodyChange {
  std::int64_t t_ns = 0;
  std::string box;
  std::string kind;   ///< place, slot, platform, lost.
  std::string where;  ///< Place name, "CARRIER:slot", or platform name.
  std::optional<Eigen::Vector3d> pos;
  std::string reason;  ///< The ledger's reason (add, pick, load, ...), "" when absent.
  int line = 0;        ///< Line number in the log (1-based; 0 = unknown).
};

/// A `node_start` or `node_end` line.
struct NodeTransition {
  std::int64_t t_ns = 0;
  bool start = true;
  std::string node;
  std::string platform;  ///< a coalition node's leader
  /// A coalition node's members (the leader among them); empty for a node of one platform.
  std::vector<std::string> members;
  std::string status;  ///< node_end only: succeeded, failed, aborted.
  std::string action;  ///< node_start only (may be "").
  std::string text;    ///< node_end only: why it failed / was aborted.
  int line = 0;
};

/// A line for the HUD: an `event` line.
struct LogEvent {
  std::int64_t t_ns = 0;
  std::string kind;  ///< allocation, failure, repair, info.
  std::string text;
  int line = 0;
};

/// A `path` line (planned path of a node).
struct PathRecord {
  std::int64_t t_ns = 0;
  std::string platform;
  std::string node;
  std::string kind;
  std::vector<Eigen::Vector3d> points;
  int line = 0;
};

/// A `message` line: one event of a protocol (or execution) message on the simulated network.
struct MessageRecord {
  std::int64_t t_ns = 0;
  std::string from, to;
  std::string category;      ///< auction, delegation, constraint, execution, other.
  std::string performative;  ///< cfp, propose, ..., "" when unknown.
  std::int64_t bytes = 0;
  std::string event;  ///< send, deliver, drop.
  int line = 0;
};

/// An `allocation` line (a step of the search) or the `allocation_summary` line (step
/// "summary", text = the readable table).
struct AllocationRecord {
  std::int64_t t_ns = 0;
  std::string step;  ///< allocate, refuse, backjump, approve, reject, proposal, ..., summary.
  std::string node, platform, text;
  int line = 0;
};

/// A `fault` line.
struct FaultRecord {
  std::int64_t t_ns = 0;
  std::string kind;  ///< crash, slowed, gust, radio-loss, partition, message-loss.
  std::string target, text;
  int line = 0;
};

/// A `repair` line.
struct RepairRecord {
  std::int64_t t_ns = 0;
  std::string failed_node, status, text;
  std::vector<std::pair<std::string, std::string>> reallocated;  ///< (node, platform).
  std::vector<std::string> lost_boxes;
  std::vector<std::pair<std::string, std::string>> impossible;  ///< (node, reason).
  int line = 0;
};

/// One node of a `schedule` line.
struct ScheduledNode {
  std::string node, name, platform, action;
  std::int64_t ts_ns = 0, te_ns = 0;  ///< Scheduled interval, mission time.
};

/// A `schedule` line (the approved plan).
struct ScheduleRecord {
  std::int64_t t_ns = 0;
  std::vector<ScheduledNode> nodes;
  int line = 0;
};

/// The whole mission as time-indexed tracks. Build with read_mission_log / parse_mission_log or
/// line by line with append() (e.g. while a simulation runs). Lines must come in time order.
class Timeline {
 public:
  Timeline() = default;

  /// Adds one parsed log line. `where` prefixes error messages (e.g. "mission.jsonl:12");
  /// `line_no` (1-based, 0 = unknown) is kept in the records for exporters to point back.
  /// Throws InputError on a malformed line; ignores unknown types and fields.
  void append(const nlohmann::json& line, const std::string& where, const std::string& base_dir,
              int line_no = 0);

  [[nodiscard]] const LogHeader& header() const { return header_; }
  [[nodiscard]] bool has_header() const { return has_header_; }
  /// First and last `t_ns` seen on any line (0, 0 when empty).
  [[nodiscard]] std::int64_t start_ns() const { return start_ns_; }
  [[nodiscard]] std::int64_t end_ns() const { return end_ns_; }

  /// Pose of `platform` at t: interpolated between the samples around t (lerp + slerp), held at
  /// the first/last sample outside them; nullopt when the platform has no pose sample at all.
  [[nodiscard]] std::optional<PoseSample> platform_pose(const std::string& platform,
                                                        std::int64_t t_ns) const;
  /// Same for a carrier; attached_to is that of the sample at or before t.
  [[nodiscard]] std::optional<CarrierSample> carrier_pose(const std::string& carrier,
                                                          std::int64_t t_ns) const;
  /// The last custody change of `box` at or before t (nullopt: never reported yet).
  [[nodiscard]] std::optional<CustodyChange> box_custody(const std::string& box,
                                                         std::int64_t t_ns) const;
  /// Node `platform` is executing at t: the last node_start not yet ended, else the pose's
  /// `node` field, else "".
  [[nodiscard]] std::string current_node(const std::string& platform, std::int64_t t_ns) const;
  /// Boxes whose custody at t is a place of kind survivor.
  [[nodiscard]] int boxes_delivered(std::int64_t t_ns) const;
  /// HUD events with t0 < t_ns <= t1, oldest first.
  [[nodiscard]] std::vector<LogEvent> events_between(std::int64_t t0, std::int64_t t1) const;

  [[nodiscard]] const std::map<std::string, std::vector<PoseSample>>& poses() const {
    return poses_;
  }
  [[nodiscard]] const std::map<std::string, std::vector<CarrierSample>>& carrier_poses() const {
    return carrier_poses_;
  }
  [[nodiscard]] const std::vector<CustodyChange>& custody() const { return custody_; }
  [[nodiscard]] const std::vector<NodeTransition>& node_transitions() const { return transitions_; }
  [[nodiscard]] const std::vector<LogEvent>& events() const { return events_; }
  [[nodiscard]] const std::vector<PathRecord>& paths() const { return paths_; }
  [[nodiscard]] const std::vector<MessageRecord>& messages() const { return messages_; }
  /// `allocation` lines and the `allocation_summary` line, in log order.
  [[nodiscard]] const std::vector<AllocationRecord>& allocation_steps() const {
    return allocation_steps_;
  }
  [[nodiscard]] const std::vector<FaultRecord>& faults() const { return faults_; }
  [[nodiscard]] const std::vector<RepairRecord>& repairs() const { return repairs_; }
  [[nodiscard]] const std::vector<ScheduleRecord>& schedules() const { return schedules_; }
  /// Lines seen per type (every line, including unknown types), for summaries and tests.
  [[nodiscard]] const std::map<std::string, std::size_t>& line_counts() const {
    return line_counts_;
  }
  /// "name action" of a node from the latest `schedule` line ("" when not scheduled).
  [[nodiscard]] std::string node_label(const std::string& node) const;
  /// Looks a place up by name (nullptr when unknown).
  [[nodiscard]] const PlaceInfo* find_place(const std::string& name) const;
  /// Looks a platform up by name (nullptr when unknown).
  [[nodiscard]] const PlatformInfo* find_platform(const std::string& name) const;

 private:
  LogHeader header_;
  bool has_header_ = false;
  std::int64_t start_ns_ = 0;
  std::int64_t end_ns_ = 0;
  bool any_line_ = false;
  MissionLogFraming framing_;  // t_ns / type / header order, as every reader checks them
  std::map<std::string, std::vector<PoseSample>> poses_;
  std::map<std::string, std::vector<CarrierSample>> carrier_poses_;
  std::vector<CustodyChange> custody_;
  std::vector<NodeTransition> transitions_;
  std::vector<LogEvent> events_;
  std::vector<PathRecord> paths_;
  std::vector<MessageRecord> messages_;
  std::vector<AllocationRecord> allocation_steps_;
  std::vector<FaultRecord> faults_;
  std::vector<RepairRecord> repairs_;
  std::vector<ScheduleRecord> schedules_;
  std::map<std::string, std::size_t> line_counts_;
  std::map<std::string, std::string> node_labels_;
};

/// Reads a mission log from `in`; `name` (the file name) prefixes errors as "name:LINE: ...";
/// `base_dir` resolves the header's relative heightmap path. Blank lines are skipped. Throws
/// InputError when a line is not JSON, lacks t_ns/type, has a malformed field, goes back in
/// time, or when the first line is not a header.
[[nodiscard]] Timeline parse_mission_log(std::istream& in, const std::string& name,
                                         const std::string& base_dir);

/// Reads the file at `path` (InputError when it cannot be opened).
[[nodiscard]] Timeline read_mission_log(const std::string& path);

/// Interpolates two samples at t (a.t_ns <= t <= b.t_ns): lerp of position and velocity,
/// shortest-arc slerp of the attitude, rotor angle unwrapped the short way; the node is a's.
[[nodiscard]] PoseSample interpolate(const PoseSample& a, const PoseSample& b, std::int64_t t_ns);

}  // namespace tstsim::render
