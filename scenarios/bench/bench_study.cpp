// `tstsim bench study`: the study runner on a 40-run allocate study (the case study under
// message loss 0 / 0.05 / 0.1 / 0.2, 10 seeds each): runs per second with 1 and 2 jobs, the
// parallel speedup, and the runner's own cost per run (study wall time with 1 job minus the
// time the runs spent in the tstsim entry, per run: process start, scenario file, result
// collection, results.csv / results.sqlite / summary / plots). Also the start-up time of a
// fresh tstsim process (what --isolation exec adds to every run).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "scenarios/cli/cli.h"
#include "scenarios/study/study_campaign.h"
#include "scenarios/study/study_process.h"
#include "scenarios/study/study_spec.h"

extern char** environ;

namespace tstsim::cli {
namespace {
namespace fs = std::filesystem;

std::string temp_folder(const char* stem) {
  std::string t = (fs::temp_directory_path() / (std::string(stem) + "-XXXXXX")).string();
  if (!mkdtemp(t.data())) throw std::runtime_error("mkdtemp failed");
  return t;
}

// Mean wall time of `tstsim --version` started afresh (ms).
double exec_start_ms(int times) {
  const std::string exe = study::self_executable();
  double total = 0;
  for (int i = 0; i < times; ++i) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    std::string a0 = exe, a1 = "--version";
    char* argv[] = {a0.data(), a1.data(), nullptr};
    const auto t0 = std::chrono::steady_clock::now();
    pid_t pid = -1;
    if (posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv, environ) == 0) {
      int st = 0;
      waitpid(pid, &st, 0);
    }
    posix_spawn_file_actions_destroy(&fa);
    total +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  return total / times;
}

}  // namespace

nlohmann::json bench_study(std::ostream& out) {
  nlohmann::ordered_json doc = {
      {"name", "bench-study"}, {"base", "case-study.json"},
      {"mode", "allocate"},    {"factors", {{"/network/loss", {0, 0.05, 0.1, 0.2}}}},
      {"repeat", 10},          {"timeout_s", 300}};
  const auto spec = study::study_from_json(doc, "bench-study#", TSTSIM_DATA_DIR);
  const std::size_t runs = spec.run_count();
  auto run = [&](int jobs, study::StudyOutcome& r) {
    const std::string dir = temp_folder("tstsim-bench-study");
    study::StudyOptions o;
    o.out = dir + "/study";
    o.jobs = jobs;
    o.child_main = [](const std::vector<std::string>& args) { return run_cli(args); };
    o.progress = study::ProgressMode::kNone;
    r = study::run_study(spec, o);
    fs::remove_all(dir);
  };
  study::StudyOutcome one, two;
  run(1, one);
  run(2, two);
  const double per_s1 = static_cast<double>(runs) / one.wall_s;
  const double per_s2 = static_cast<double>(runs) / two.wall_s;
  const double self_ms = one.child_self_s / static_cast<double>(runs) * 1e3;
  const double overhead_ms = (one.wall_s - one.child_self_s) / static_cast<double>(runs) * 1e3;
  const double marginal_ms =
      (one.wall_s - one.child_self_s - one.outputs_s) / static_cast<double>(runs) * 1e3;
  const double start_ms = exec_start_ms(5);
  char buf[768];
  std::snprintf(buf, sizeof buf,
                "study: %zu allocate runs of the case study (message loss x 10 seeds), %d "
                "core(s)\n"
                "  jobs 1: %.2f s, %.1f runs/s (%zu ok)\n"
                "  jobs 2: %.2f s, %.1f runs/s, parallel speedup %.2f\n"
                "  a run's own work %.1f ms; runner overhead %.1f ms per run (%.1f ms without "
                "the results files, written once in %.2f s)\n"
                "  a fresh tstsim process starts in %.1f ms (--isolation exec adds this)\n",
                runs, study::available_cores(), one.wall_s, per_s1,
                one.status.count("ok") ? one.status.at("ok") : 0, two.wall_s, per_s2,
                per_s2 / per_s1, self_ms, overhead_ms, marginal_ms, one.outputs_s, start_ms);
  out << buf;
  return {{"runs", runs},
          {"cores", study::available_cores()},
          {"wall_s_jobs1", one.wall_s},
          {"wall_s_jobs2", two.wall_s},
          {"runs_per_s_jobs1", per_s1},
          {"runs_per_s_jobs2", per_s2},
          {"parallel_speedup", per_s2 / per_s1},
          {"run_self_ms", self_ms},
          {"overhead_ms_per_run", overhead_ms},
          {"overhead_ms_per_run_without_outputs", marginal_ms},
          {"outputs_s", one.outputs_s},
          {"exec_start_ms", start_ms}};
}

}  // namespace tstsim::cli
