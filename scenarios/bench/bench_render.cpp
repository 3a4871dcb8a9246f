// `tstsim bench render`: end-to-end frames per second (render + ffmpeg encode) at 1280x720 for
// the case-study scene (case-study heightmap when present, synthetic 3-helicopter mission), and
// the same encoder pipeline fed a blank frame, so the render cost reads as a ratio against it.
#include <sys/resource.h>

#include <chrono>
#include <filesystem>
#include <ostream>
#include <vector>

#include "render/mission_log.h"
#include "render/renderer.h"
#include "render/synthetic_log.h"
#include "render/video.h"
#include "scenarios/cli/cli.h"

namespace tstsim::cli {
namespace {

// CPU seconds used so far by this process (all threads, llvmpipe's included) and by reaped
// children (ffmpeg).
double cpu_seconds(int who) {
  rusage u{};
  getrusage(who, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

}  // namespace

nlohmann::json bench_render(std::ostream& out) {
  namespace fs = std::filesystem;
  using Clock = std::chrono::steady_clock;
  const fs::path dir = fs::temp_directory_path() / "tstsim-bench-render";
  fs::create_directories(dir);
  render::SyntheticLogOptions opts;
  const std::string case_study = render::case_study_heightmap_path();
  if (!case_study.empty()) {
    opts.heightmap = case_study;
    opts.metres_per_pixel = 4.0;
    opts.height_scale = 0.01;
    opts.scenario = "case-study (synthetic flights)";
  }
  const std::string log = (dir / "mission.jsonl").string();
  render::write_synthetic_log(log, opts);
  const render::Timeline timeline = render::read_mission_log(log);
  out << "scene: " << (case_study.empty() ? std::string("procedural terrain") : case_study)
      << ", 3 helicopters, carrier, 5 boxes\n";

  render::RenderJob job;
  job.render.width = 1280;
  job.render.height = 720;
  job.fps = 30;
  // 300 frames (10 s of video) spread over the whole mission.
  constexpr int kFrames = 300;
  job.render.speed =
      static_cast<double>(timeline.end_ns() - timeline.start_ns()) / 1e9 / ((kFrames - 1) / 30.0);
  nlohmann::json result;

  // Render only (no encode), for reference.
  {
    render::SceneRenderer r(timeline, render::scene_terrain(timeline), job.render);
    const render::PlaybackClock clock{timeline.start_ns(), job.render.speed, job.fps};
    std::vector<std::uint8_t> buf;
    r.render(clock.frame_time_ns(0), 0.0);  // warm-up (shader JIT)
    constexpr int kRenderFrames = 90;
    const auto t0 = Clock::now();
    for (int k = 0; k < kRenderFrames; ++k) {
      r.render(clock.frame_time_ns(k * 3), k * 3 / 30.0);
      r.read_rgb_bottom_up(buf);
    }
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    result["render_only_fps_720p"] = kRenderFrames / s;
    result["terrain_triangles"] = r.stats().terrain_triangles;
    result["helicopter_triangles"] = r.stats().helicopter_triangles;
    out << "GL: " << r.stats().gl << '\n';
    out << "terrain triangles: " << r.stats().terrain_triangles
        << ", helicopter triangles: " << r.stats().helicopter_triangles << '\n';
    out << "render + glReadPixels only: " << kRenderFrames / s << " fps at 1280x720\n";
  }

  job.out = (dir / "bench.mp4").string();
  const double self0 = cpu_seconds(RUSAGE_SELF), child0 = cpu_seconds(RUSAGE_CHILDREN);
  const auto t0 = Clock::now();
  const auto r = render::render_mission(timeline, job);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  const double self_cpu = cpu_seconds(RUSAGE_SELF) - self0;
  const double ffmpeg_cpu = cpu_seconds(RUSAGE_CHILDREN) - child0;
  const double frames = static_cast<double>(r.frames);
  result["fps_720p"] = frames / s;
  result["frames"] = r.frames;
  result["render_cpu_ms_per_frame"] = 1e3 * self_cpu / frames;
  result["encode_cpu_ms_per_frame"] = 1e3 * ffmpeg_cpu / frames;
  // What 2 otherwise idle cores could reach if the work were spread perfectly over them: an
  // upper bound that is independent of how busy the machine was during the run.
  result["fps_720p_cpu_bound_2_cores"] = 2.0 * frames / (self_cpu + ffmpeg_cpu);
  out << "end to end (render + libx264 encode via pipe): " << r.frames << " frames in " << s
      << " s = " << frames / s << " fps at 1280x720 (target >= 30)\n";
  out << "CPU per frame: render " << 1e3 * self_cpu / frames << " ms + encode "
      << 1e3 * ffmpeg_cpu / frames << " ms => at most " << 2.0 * frames / (self_cpu + ffmpeg_cpu)
      << " fps on 2 idle cores\n";

  // The encoder alone: the same writer (pipe, writer thread, libx264 settings), the same frame
  // count and size, every frame blank. An upper bound on fps_720p.
  {
    const std::vector<std::uint8_t> blank(static_cast<std::size_t>(job.render.width) *
                                              static_cast<std::size_t>(job.render.height) * 3,
                                          0);
    const double child_before = cpu_seconds(RUSAGE_CHILDREN);
    const auto e0 = Clock::now();
    render::FfmpegVideoWriter writer((dir / "blank.mp4").string(), job.render.width,
                                     job.render.height, job.fps);
    for (int k = 0; k < kFrames; ++k) writer.write_frame(blank);
    writer.finish();
    const double es = std::chrono::duration<double>(Clock::now() - e0).count();
    const double encode_cpu = cpu_seconds(RUSAGE_CHILDREN) - child_before;
    result["fps_720p_encode_only"] = kFrames / es;
    result["encode_only_cpu_ms_per_frame"] = 1e3 * encode_cpu / kFrames;
    out << "encoder alone (blank frames, same pipe and libx264 settings): " << kFrames
        << " frames in " << es << " s = " << kFrames / es << " fps at 1280x720; end to end runs at "
        << (frames / s) / (kFrames / es) << " of it\n";
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  return result;
}

}  // namespace tstsim::cli
