#pragma once
// The `tstsim` command: each subcommand lives in its own scenarios/cmd_*.cpp and is added to the
// app by an add_*_command function; each module's benchmark is a bench_* function run by
// `tstsim bench NAME [--json]`.

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace tstsim::cli {

/// A benchmark: prints its human-readable figures to `out` as it goes and returns the same
/// figures as one flat JSON object (the keys are an interface; see each issue).
using BenchFn = nlohmann::json (*)(std::ostream& out);

/// A seed given on the command line: decimal digits only, 0 .. 2^64 - 1. Anything else ("-1",
/// "18446744073709551616", "1e23", "abc") is an InputError at `option`.
[[nodiscard]] std::uint64_t parse_seed(const std::string& text, const std::string& option);
/// Adds `--seed` to `cmd`: the text is checked by parse_seed and stored into `seed`, which must
/// outlive the parse.
CLI::Option* add_seed_option(CLI::App* cmd, std::optional<std::uint64_t>& seed,
                             const std::string& description);

/// Exit with `code` from inside a subcommand callback (CLI11 turns it into the process exit code).
[[noreturn]] void exit_with(int code);

// Benchmarks (scenarios/bench_*.cpp).
nlohmann::json bench_allocate(std::ostream& out);
/// `bench allocate`; `quick` skips the growth rows above 400 nodes (and so
/// `scale_1000x20_cpu_s` and `messages_per_node`).
nlohmann::json bench_allocate(std::ostream& out, bool quick);
/// `bench allocate --only scale`: `only_scale` runs the 998-node growth row alone (its growth
/// entry and the `scale_1000x20_*` keys; for profiling and cpu comparisons).
nlohmann::json bench_allocate(std::ostream& out, bool quick, bool only_scale);
nlohmann::json bench_des(std::ostream& out);
nlohmann::json bench_legs(std::ostream& out);
nlohmann::json bench_physics(std::ostream& out);
nlohmann::json bench_quality(std::ostream& out);
/// `bench quality` on `mrta_instances` generated MRTA instances (50 by default) and a tenth as
/// many (at least one) seeds of each Table 1 family; InputError outside [1, 10000].
nlohmann::json bench_quality(std::ostream& out, int mrta_instances);
nlohmann::json bench_render(std::ostream& out);
nlohmann::json bench_stn(std::ostream& out);
nlohmann::json bench_study(std::ostream& out);

// Subcommands (scenarios/cmd_*.cpp).
void add_bench_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_validate_command(CLI::App& app);
void add_allocate_command(CLI::App& app);
void add_generate_command(CLI::App& app);
/// `generate mrta` under the `generate` command (scenarios/cmd_import.cpp).
void add_generate_mrta_command(CLI::App* gen);
/// `import mrta` (scenarios/cmd_import.cpp).
void add_import_command(CLI::App& app);
void add_table1_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_replay_command(CLI::App& app);
void add_export_command(CLI::App& app);
/// Exports the mission log at `log_path` to the MCAP file `out_path` (written atomically) with
/// chunk `compression` "zstd", "lz4" or "none"; prints sizes and counts on stderr. Throws
/// InputError for a bad log, option or output folder.
void export_mcap_file(const std::string& log_path, const std::string& out_path,
                      const std::string& compression);
void add_study_command(CLI::App& app);

/// The whole `tstsim` command line: parse `argv`, run the subcommand, return the exit code (0 ok,
/// 1 a normal negative outcome, 2 bad input, 3 a violated invariant). main() is this; a study's
/// forked child runs it too (scenarios/study/study_process.h).
int run_cli(int argc, char** argv);
/// Same with argv after the program name.
int run_cli(const std::vector<std::string>& args);
/// One-line summary of a TST file (nodes, constraints, consistent or not); throws InputError.
std::string validate_tst_file(const std::string& path);

}  // namespace tstsim::cli
