#pragma once
// The three error tiers of tstsim:
//  1. internal invariants: TSTSIM_DEMAND(cond) aborts with file:line (a bug, never bad input);
//  2. bad input (files, CLI values, scenario contents): tstsim::InputError with where + what;
//  3. normal outcomes ("no path", "inconsistent", "allocation failed") are status values.

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace tstsim {

/// Bad user input. `where` locates it (file, file + JSON pointer, line:column, option name);
/// `what` says what was found and what was expected. The CLI prints "error: WHERE: WHAT" and
/// exits with code 2.
class InputError : public std::runtime_error {
 public:
  InputError(std::string where, std::string what)
      : std::runtime_error(where.empty() ? what : where + ": " + what),
        where_(std::move(where)),
        what_(std::move(what)) {}

  /// Location of the bad input, e.g. "scenario.json#/fleet/2/cruise_speed".
  [[nodiscard]] const std::string& where() const noexcept { return where_; }
  /// What was wrong and what was expected.
  [[nodiscard]] const std::string& detail() const noexcept { return what_; }

 private:
  std::string where_;
  std::string what_;
};

namespace detail {
[[noreturn]] inline void demand_failed(const char* cond, const char* file, int line,
                                       const char* msg) {
  std::fprintf(stderr, "tstsim: internal invariant failed: %s (%s) at %s:%d\n", cond,
               msg ? msg : "", file, line);
  std::abort();
}
}  // namespace detail

}  // namespace tstsim

/// Internal invariant check, active in every build type. Aborts with file:line on failure.
#define TSTSIM_DEMAND(cond)                                                           \
  do {                                                                                \
    if (!(cond)) ::tstsim::detail::demand_failed(#cond, __FILE__, __LINE__, nullptr); \
  } while (false)

/// Same, with a short message.
#define TSTSIM_DEMAND_MSG(cond, msg)                                              \
  do {                                                                            \
    if (!(cond)) ::tstsim::detail::demand_failed(#cond, __FILE__, __LINE__, msg); \
  } while (false)
