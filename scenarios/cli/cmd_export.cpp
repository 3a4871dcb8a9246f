// `tstsim export mcap DIR/mission.jsonl --out mission.mcap [--compression zstd|lz4|none]`: a
// mission log as an MCAP file for Foxglove and Rerun (docs/replay.md). `tstsim run --mcap FILE`
// calls the same export on the log it has just written.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "common/error.h"
#include "render/mcap/mission_mcap.h"
#include "render/mission_log.h"
#include "scenarios/cli/cli.h"
#include "scenarios/scenario.h"

#ifndef TSTSIM_VERSION
#define TSTSIM_VERSION "unknown"
#endif

namespace tstsim::cli {

void export_mcap_file(const std::string& log_path, const std::string& out_path,
                      const std::string& compression) {
  render::mcap::McapExportOptions o;
  o.compression = render::mcap::parse_compression(compression);
  o.tstsim_version = TSTSIM_VERSION;
  o.log_name = std::filesystem::path(log_path).filename().string();
  const std::filesystem::path out(out_path);
  std::error_code ec;
  if (!out.parent_path().empty() && !std::filesystem::is_directory(out.parent_path(), ec))
    throw InputError("--out", "folder '" + out.parent_path().string() + "' does not exist");
  // The wall clock only measures the export for the message below; it is not in the file.
  const auto t0 = std::chrono::steady_clock::now();
  const render::Timeline timeline = render::read_mission_log(log_path);
  const render::mcap::McapExport e = render::mcap::export_mission_mcap(timeline, o);
  scenarios::write_file_atomic(out_path, e.bytes);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::uint64_t total = 0;
  std::string counts;
  for (const auto& [topic, n] : e.topic_counts) {
    total += n;
    counts += (counts.empty() ? "" : ", ") + topic + " " + std::to_string(n);
  }
  std::fprintf(stderr, "wrote %s: %.1f MB, %llu messages (%s), terrain %zu triangles, %.2f s\n",
               out_path.c_str(), static_cast<double>(e.bytes.size()) / 1e6,
               static_cast<unsigned long long>(total), counts.c_str(), e.terrain_triangles, s);
}

void add_export_command(CLI::App& app) {
  struct Args {
    std::string log;
    std::string out;
    std::string compression = "zstd";
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("export", "export a mission log to another format");
  cmd->require_subcommand(1);
  auto* mcap = cmd->add_subcommand(
      "mcap", "a mission log (mission.jsonl) as an MCAP file for Foxglove and Rerun");
  mcap->add_option("log", a->log, "mission log (mission.jsonl)")->required();
  mcap->add_option("--out,-o", a->out, "MCAP file to write")->required();
  mcap->add_option("--compression", a->compression, "chunk compression: zstd, lz4 or none")
      ->capture_default_str();
  mcap->callback([a] { export_mcap_file(a->log, a->out, a->compression); });
}

}  // namespace tstsim::cli
