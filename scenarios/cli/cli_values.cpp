// Command-line values shared by several subcommands: seeds.
#include <cctype>
#include <limits>

#include "common/error.h"
#include "scenarios/cli/cli.h"

namespace tstsim::cli {

std::uint64_t parse_seed(const std::string& text, const std::string& option) {
  const std::string expected =
      "expected a seed: a whole number 0..18446744073709551615 (2^64 - 1), got '" + text + "'";
  if (text.empty() || text.size() > 20) throw InputError(option, expected);
  std::uint64_t v = 0;
  for (char c : text) {
    if (!std::isdigit(static_cast<unsigned char>(c))) throw InputError(option, expected);
    const auto d = static_cast<std::uint64_t>(c - '0');
    if (v > (std::numeric_limits<std::uint64_t>::max() - d) / 10)
      throw InputError(option, expected);
    v = v * 10 + d;
  }
  return v;
}

CLI::Option* add_seed_option(CLI::App* cmd, std::optional<std::uint64_t>& seed,
                             const std::string& description) {
  // Read as text: CLI11 would take "-1" as 2^64 - 1 and "2^64" as a wrap-around.
  return cmd->add_option_function<std::string>(
      "--seed", [&seed](const std::string& text) { seed = parse_seed(text, "--seed"); },
      description);
}

}  // namespace tstsim::cli
