// `tstsim render LOG.jsonl --out video.mp4 [--size WxH] [--fps F] [--speed S]
//  [--camera overview|chase:P1|scripted[:FILE]] [--frames DIR]`: a mission log to a video.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "common/error.h"
#include "render/mission_log.h"
#include "render/progress.h"
#include "render/renderer.h"
#include "render/video.h"
#include "scenarios/cli/cli.h"

namespace tstsim::cli {
namespace {

struct RenderArgs {
  std::string log;
  std::string out;
  std::string size = "1280x720";
  int fps = 30;
  double speed = 60.0;
  std::string camera = "overview";
  std::string frames;
  bool no_hud = false;
};

void run_render(const RenderArgs& a) {
  if (a.out.empty() && a.frames.empty())
    throw InputError("--out", "give a video file with --out and/or a folder with --frames");
  render::RenderJob job;
  const auto [w, h] = render::parse_size(a.size);
  job.render.width = w;
  job.render.height = h;
  job.render.speed = a.speed;
  job.render.hud = !a.no_hud;
  job.render.camera = render::parse_camera_spec(a.camera);
  job.fps = a.fps;
  job.out = a.out;
  job.frames_dir = a.frames;
  const render::Timeline timeline = render::read_mission_log(a.log);
  render::ProgressBar bar;
  const auto result = render::render_mission(
      timeline, job, [&](std::int64_t done, std::int64_t total) { bar.update(done, total); });
  std::cout << "rendered " << result.frames << " frames";
  if (!a.out.empty()) std::cout << " to " << a.out;
  if (!a.frames.empty()) std::cout << (a.out.empty() ? " to " : " and ") << a.frames << "/";
  std::cout << '\n';
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand("render",
                                 "render a mission log (mission.jsonl) to a video or "
                                 "PNG frames, off-screen");
  cmd->add_option("log", args->log, "mission log (mission.jsonl)")->required();
  cmd->add_option("--out,-o", args->out, "video file to write (H.264 MP4 via ffmpeg)");
  cmd->add_option("--size", args->size, "frame size WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--fps", args->fps, "video frames per second")->capture_default_str();
  cmd->add_option("--speed", args->speed, "playback speed (mission seconds per video second)")
      ->capture_default_str();
  cmd->add_option("--camera", args->camera,
                  "overview, chase:PLATFORM, scripted or scripted:FILE.json")
      ->capture_default_str();
  cmd->add_option("--frames", args->frames, "also (or instead) write PNG frames to this folder");
  cmd->add_flag("--no-hud", args->no_hud, "leave out the heads-up overlay");
  cmd->callback([args] { run_render(*args); });
}

}  // namespace tstsim::cli
