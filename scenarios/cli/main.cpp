// Entry point of the `tstsim` command-line program.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>

#include "common/error.h"
#include "scenarios/cli/cli.h"
#include "scenarios/study/study_version.h"

#ifndef TSTSIM_VERSION
#define TSTSIM_VERSION "unknown"
#endif

namespace tstsim::cli {
void exit_with(int code) { throw CLI::RuntimeError(code); }
}  // namespace tstsim::cli

namespace tstsim::cli {
namespace {

std::string subcommand_list(CLI::App& app) {
  std::string names;
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    names += (names.empty() ? "" : ", ") + sub->get_name();
  return names;
}

// CLI11 reports a word that names no subcommand as "A subcommand is required" (or as an
// unexpected argument): name the word and the commands there are instead.
void check_command_words(CLI::App& app, int argc, char** argv) {
  CLI::App* cur = &app;
  std::string path = "tstsim";
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') return;  // options: CLI11 checks them
    CLI::App* next = nullptr;
    for (CLI::App* sub : cur->get_subcommands([](CLI::App*) { return true; }))
      if (sub->check_name(word)) next = sub;
    if (next == nullptr) {
      if (cur->get_require_subcommand_min() > 0)
        throw InputError(path, "unknown command '" + word +
                                   "' (expected one of: " + subcommand_list(*cur) + ")");
      return;
    }
    cur = next;
    path += " " + word;
  }
  if (cur->get_require_subcommand_min() > 0)
    throw InputError(path, "no command given (expected one of: " + subcommand_list(*cur) +
                               "; see " + path + " --help)");
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{
      "tstsim: allocate Task Specification Tree missions to teams of unmanned helicopters and fly "
      "them in a physics-backed discrete-event simulation"};
  app.set_version_flag("--version", std::string("tstsim ") + TSTSIM_VERSION + " (commit " +
                                        tstsim::study::source_commit() + ")");
  app.require_subcommand(1);
  tstsim::cli::add_bench_command(app);
  tstsim::cli::add_render_command(app);
  tstsim::cli::add_validate_command(app);
  tstsim::cli::add_allocate_command(app);
  tstsim::cli::add_generate_command(app);
  tstsim::cli::add_import_command(app);
  tstsim::cli::add_table1_command(app);
  tstsim::cli::add_run_command(app);
  tstsim::cli::add_replay_command(app);
  tstsim::cli::add_export_command(app);
  tstsim::cli::add_study_command(app);
  try {
    check_command_words(app, argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // exit_with(code) from a subcommand
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    // The option parser's own errors are bad input like any other: one line, exit code 2.
    std::cerr << "error: " << e.what() << " (see tstsim --help)\n";
    return 2;
  } catch (const tstsim::InputError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the program could not use (an output folder onto a file, no permission).
    std::cerr << "error: " << e.path1().string() << ": " << e.code().message() << '\n';
    return 2;
  } catch (const std::exception& e) {
    // Not bad input, not a normal outcome: a failure no check anticipated (README).
    std::cerr << "error: unexpected failure: " << e.what() << '\n';
    return 3;
  }
  return 0;
}

int run_cli(const std::vector<std::string>& args) {
  std::vector<std::string> storage;
  storage.reserve(args.size() + 1);
  storage.emplace_back("tstsim");
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  return run_cli(static_cast<int>(storage.size()), argv.data());
}

}  // namespace tstsim::cli

int main(int argc, char** argv) { return tstsim::cli::run_cli(argc, argv); }
