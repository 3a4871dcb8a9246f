#include "delegation/improve.h"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>

#include "common/error.h"

namespace tstsim::delegation {
namespace {

constexpr const char* kExpected =
    "expected messages=N, checks=N, protocol_s=X, cpu_s=X or unlimited (N a positive integer, "
    "X a positive number of seconds)";

}  // namespace

ImproveBudget improve_budget_from_string(const std::string& text, const std::string& where) {
  ImproveBudget b;
  if (text == "unlimited") {
    b.kind = ImproveBudget::Kind::kUnlimited;
    return b;
  }
  const auto eq = text.find('=');
  const std::string key = eq == std::string::npos ? text : text.substr(0, eq);
  const std::string value = eq == std::string::npos ? std::string() : text.substr(eq + 1);
  auto bad = [&] {
    return InputError(where, "bad improvement budget '" + text + "' (" + kExpected + ")");
  };
  if (value.empty()) throw bad();
  if (key == "messages" || key == "checks") {
    if (value.find_first_not_of("0123456789") != std::string::npos || value.size() > 18)
      throw bad();
    b.count = std::stoull(value);
    if (b.count == 0) throw bad();
    b.kind = key == "messages" ? ImproveBudget::Kind::kMessages : ImproveBudget::Kind::kChecks;
    return b;
  }
  if (key == "protocol_s" || key == "cpu_s") {
    double x = 0.0;
    std::size_t used = 0;
    try {
      x = std::stod(value, &used);
    } catch (const std::exception&) {
      throw bad();
    }
    if (used != value.size() || !std::isfinite(x) || x <= 0.0 || x > 1e9) throw bad();
    if (key == "cpu_s") {
      b.kind = ImproveBudget::Kind::kCpuTime;
      b.cpu_s = x;
    } else {
      b.kind = ImproveBudget::Kind::kProtocolTime;
      b.protocol = des::Time::from_seconds(x);
    }
    return b;
  }
  throw bad();
}

std::string to_string(const ImproveBudget& b) {
  char buf[64];
  switch (b.kind) {
    case ImproveBudget::Kind::kNone:
      return "none";
    case ImproveBudget::Kind::kUnlimited:
      return "unlimited";
    case ImproveBudget::Kind::kMessages:
      return "messages=" + std::to_string(b.count);
    case ImproveBudget::Kind::kChecks:
      return "checks=" + std::to_string(b.count);
    case ImproveBudget::Kind::kProtocolTime:
      std::snprintf(buf, sizeof buf, "protocol_s=%g", b.protocol.to_seconds());
      return buf;
    case ImproveBudget::Kind::kCpuTime:
      std::snprintf(buf, sizeof buf, "cpu_s=%g", b.cpu_s);
      return buf;
  }
  return "?";
}

void ImproveClock::start(std::uint64_t messages, des::Time now, std::uint64_t checks) {
  if (started) return;
  started = true;
  messages0 = messages;
  time0 = now;
  checks0 = checks;
  cpu0 = thread_cpu_seconds();
}

bool ImproveClock::spent(const ImproveBudget& b, std::uint64_t messages, des::Time now,
                         std::uint64_t checks) const {
  if (!started) return false;
  switch (b.kind) {
    case ImproveBudget::Kind::kNone:
    case ImproveBudget::Kind::kUnlimited:
      return false;
    case ImproveBudget::Kind::kMessages:
      return messages - messages0 >= b.count;
    case ImproveBudget::Kind::kChecks:
      return checks - checks0 >= b.count;
    case ImproveBudget::Kind::kProtocolTime:
      return now - time0 >= b.protocol;
    case ImproveBudget::Kind::kCpuTime:
      return thread_cpu_seconds() - cpu0 >= b.cpu_s;
  }
  return false;
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

}  // namespace tstsim::delegation
