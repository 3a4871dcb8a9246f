#pragma once
// Cameras: an overview of the whole area, a chase camera on one platform, and a scripted path of
// key frames. Each is a pure function of mission time (no state between frames), so the same log
// and options give the same frames.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace tstsim::render {

class Timeline;
struct HeightGrid;

/// Where the camera is and what it looks at (world frame, metres).
struct CameraPose {
  Eigen::Vector3d eye{0.0, -100.0, 100.0};
  Eigen::Vector3d target{0.0, 0.0, 0.0};
  Eigen::Vector3d up{0.0, 0.0, 1.0};
  double fov_y_deg = 45.0;
};

/// A key of the scripted camera: at `u` (fraction of the mission, 0..1) the camera is at `eye`
/// looking at `target`; between keys positions are interpolated with smoothstep easing.
struct CameraKey {
  double u = 0.0;
  Eigen::Vector3d eye{0.0, 0.0, 0.0};
  Eigen::Vector3d target{0.0, 0.0, 0.0};
};

enum class CameraMode { kOverview, kChase, kScripted };

/// What --camera selected.
struct CameraSpec {
  CameraMode mode = CameraMode::kOverview;
  std::string platform;         ///< kChase: the platform followed.
  std::vector<CameraKey> keys;  ///< kScripted: empty = a built-in orbit of the area.
};

/// Parses "overview", "chase:P1", "scripted" or "scripted:FILE.json" (a JSON array of
/// {"u": 0..1, "eye": [x,y,z], "target": [x,y,z]}). Throws InputError(option, ...) otherwise.
[[nodiscard]] CameraSpec parse_camera_spec(const std::string& text,
                                           const std::string& option = "--camera");

/// The camera at mission time t. `grid` gives the area and keeps cameras above ground.
/// Throws InputError when a chase camera names a platform with no poses in the log.
[[nodiscard]] CameraPose camera_at(const CameraSpec& spec, const Timeline& timeline,
                                   const HeightGrid& grid, std::int64_t t_ns);

/// The built-in scripted path: a three-quarter orbit around the area, descending.
[[nodiscard]] std::vector<CameraKey> default_camera_path(const HeightGrid& grid);

/// Column-major view matrix (world -> eye).
[[nodiscard]] Eigen::Matrix4f view_matrix(const CameraPose& pose);
/// Column-major GL perspective projection.
[[nodiscard]] Eigen::Matrix4f perspective(double fov_y_deg, double aspect, double near_m,
                                          double far_m);

}  // namespace tstsim::render
