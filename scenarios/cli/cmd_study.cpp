// `tstsim study SPEC --out DIR [--jobs N] [--list] [--runs 3,7-9] [--shard I/N] [--force]`,
// `tstsim study merge DIR... --out MERGED`, `tstsim study slurm SPEC --out DIR [--array K]
// [--throttle P]`: parameter studies, every run its own process (docs/study-format.md).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/study/study_campaign.h"
#include "scenarios/study/study_slurm.h"
#include "scenarios/study/study_spec.h"

namespace tstsim::cli {
namespace {

std::string status_text(const std::map<std::string, std::size_t>& status) {
  std::string out;
  for (const char* st : {"ok", "no-allocation", "failed", "crashed", "timeout"}) {
    const auto it = status.find(st);
    if (it == status.end()) continue;
    out += (out.empty() ? "" : ", ") + std::to_string(it->second) + " " + st;
  }
  return out.empty() ? "none" : out;
}

void add_merge(CLI::App& study) {
  struct Opts {
    std::vector<std::string> inputs;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = study.add_subcommand(
      "merge",
      "combine shard folders of one study into one study folder (the same files as a "
      "local run)");
  cmd->add_option("dirs", o->inputs, "shard folders")->required();
  cmd->add_option("--out", o->out, "merged study folder")->required();
  cmd->callback([o] {
    const auto m = study::merge_studies(o->inputs, o->out);
    std::cout << "merged " << m.merged << " run(s) from " << o->inputs.size()
              << " folder(s): " << m.recorded << " of " << m.total << " runs recorded ("
              << status_text(m.status) << ")\nwrote " << o->out
              << "/results.csv, results.sqlite, summary.csv, summary.md, "
              << "plots/\n";
    if (m.recorded < m.total)
      std::cout << "missing " << (m.total - m.recorded) << " run(s): `tstsim study SPEC --out "
                << o->out << "` runs them\n";
  });
}

void add_slurm(CLI::App& study) {
  struct Opts {
    std::string spec, out, partition, time;
    std::optional<long> array, throttle;
    int cpus = 1;
    bool force = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = study.add_subcommand(
      "slurm",
      "write DIR/study.sbatch (a Slurm job array of shards), DIR/merge.sbatch and "
      "DIR/submit.sh");
  cmd->add_option("spec", o->spec, "study file (docs/study-format.md)")->required();
  cmd->add_option("--out", o->out, "study folder (shared by the cluster's nodes)")->required();
  cmd->add_option("--array", o->array,
                  "array tasks K (default: min(runs, MaxArraySize, 1000)); task I runs shard "
                  "I/K");
  cmd->add_option("--throttle", o->throttle, "at most P array tasks at once (--array=...%P)");
  cmd->add_option("--cpus-per-task", o->cpus, "CPUs per task (the shard's --jobs)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--partition", o->partition, "Slurm partition (default: the cluster's)");
  cmd->add_option("--time", o->time, "time limit per array task (Slurm syntax)");
  cmd->add_flag("--force", o->force, "discard a folder made by another spec or version");
  cmd->callback([o] {
    const auto spec = study::load_study(o->spec);
    study::SlurmOptions so;
    so.out = o->out;
    so.array = o->array;
    so.throttle = o->throttle;
    so.cpus_per_task = o->cpus;
    so.partition = o->partition;
    so.time_limit = o->time;
    so.force = o->force;
    so.exe = study::self_executable();
    const auto plan = study::write_slurm_scripts(spec, so);
    for (const auto& n : plan.notes) std::cerr << "note: " << n << '\n';
    std::cout << "study '" << spec.name << "': " << spec.run_count() << " runs in " << plan.tasks
              << " array task(s)";
    if (plan.max_array_size) std::cout << " (MaxArraySize " << *plan.max_array_size << ")";
    std::cout << "\nwrote " << o->out << "/study.sbatch, " << o->out << "/merge.sbatch, " << o->out
              << "/submit.sh\nsubmit with: " << o->out << "/submit.sh [--wait]\n";
  });
}

}  // namespace

void add_study_command(CLI::App& app) {
  struct Opts {
    std::string spec, out, runs, shard, isolation = "fork", progress = "auto";
    int jobs = 0;
    bool list = false, force = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "study",
      "run a parameter study: a grid of factors x seeds, every run its own process; "
      "results.csv, results.sqlite, summary.csv, summary.md, plots");
  cmd->add_option("spec", o->spec, "study file (docs/study-format.md)");
  cmd->add_option("--out", o->out, "study folder (created; running again resumes)");
  cmd->add_option("--jobs,-j", o->jobs, "runs at once (default: the number of cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--list", o->list,
                "print run index, factor values and seed of every run; run none");
  cmd->add_option("--runs", o->runs, "only these runs, e.g. 3,7-9");
  cmd->add_option("--shard", o->shard, "only shard I of N (runs whose index mod N is I), e.g. 0/4");
  cmd->add_flag("--force", o->force,
                "run into a folder made by another spec or version: discard its runs first");
  cmd->add_option("--isolation", o->isolation,
                  "fork (default: fork this process per run) | exec (start tstsim afresh)")
      ->check(CLI::IsMember({"fork", "exec"}));
  cmd->add_option("--progress", o->progress, "auto | bar | lines | none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
  add_merge(*cmd);
  add_slurm(*cmd);
  cmd->require_subcommand(0, 1);
  cmd->callback([o, cmd] {
    if (!cmd->get_subcommands().empty()) return;
    if (o->spec.empty()) throw InputError("study", "expected a study file (or merge / slurm)");
    const auto spec = study::load_study(o->spec);
    std::optional<std::vector<std::size_t>> runs;
    if (!o->runs.empty()) runs = study::parse_run_list(o->runs, spec.run_count(), "--runs");
    std::optional<study::Shard> shard;
    if (!o->shard.empty()) shard = study::parse_shard(o->shard, "--shard");
    const auto selected = study::select_runs(spec, runs, shard);
    if (o->list) {
      std::cout << study::list_runs(spec, selected);
      return;
    }
    if (o->out.empty()) throw InputError("--out", "expected the study folder (--out DIR)");
    study::StudyOptions so;
    so.out = o->out;
    so.jobs = o->jobs;
    so.runs = runs;
    so.shard = shard;
    so.force = o->force;
    so.isolation = o->isolation == "exec" ? study::Isolation::kExec : study::Isolation::kFork;
    so.child_main = [](const std::vector<std::string>& args) { return run_cli(args); };
    so.progress = o->progress == "bar"     ? study::ProgressMode::kBar
                  : o->progress == "lines" ? study::ProgressMode::kLines
                  : o->progress == "none"  ? study::ProgressMode::kNone
                                           : study::ProgressMode::kAuto;
    const auto r = study::run_study(spec, so);
    std::cout << "study '" << spec.name << "': ran " << r.ran << " run(s) (" << r.already_done
              << " already done) of " << r.selected << " selected; " << r.recorded << " of "
              << spec.run_count() << " recorded (" << status_text(r.status) << ")\nwrote " << o->out
              << "/results.csv, results.sqlite, summary.csv, summary.md, plots/\n";
    if (r.interrupted) {
      std::cerr << "interrupted: the same command resumes the study\n";
      exit_with(130);
    }
  });
}

}  // namespace tstsim::cli
