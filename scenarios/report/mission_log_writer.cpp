#include "scenarios/report/mission_log_writer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "common/json_input.h"

namespace tstsim::scenarios {
namespace {

// printf's "%.*f" (std::to_chars with a precision rounds the exact binary value the same way),
// then trailing zeros and a trailing point trimmed, "-0" -> "0"; no allocation.
void append_number(std::string& out, double v, int decimals) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[400];  // |v| < 1.8e308: at most 309 integer digits, a sign, a point and `decimals`
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  TSTSIM_DEMAND(r.ec == std::errc());
  char* end = r.ptr;
  if (std::find(buf, end, '.') != end) {
    while (end > buf && end[-1] == '0') --end;
    if (end > buf && end[-1] == '.') --end;
  }
  if (end - buf == 2 && buf[0] == '-' && buf[1] == '0') {
    out += '0';
    return;
  }
  out.append(buf, end);
}

// A JSON string as nlohmann::json dumps it: names of printable ASCII without quotes or
// backslashes (every name in practice) are copied as they are, anything else goes through
// nlohmann (escapes, UTF-8 checks).
void append_string(std::string& out, const std::string& s) {
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u > 0x7e || c == '"' || c == '\\') {
      out += nlohmann::json(s).dump();
      return;
    }
  }
  out += '"';
  out += s;
  out += '"';
}

void dump_into(std::string& out, const nlohmann::ordered_json& j, int decimals) {
  using V = nlohmann::ordered_json::value_t;
  switch (j.type()) {
    case V::object: {
      out += '{';
      bool first = true;
      for (auto it = j.begin(); it != j.end(); ++it) {
        if (!first) out += ',';
        first = false;
        append_string(out, it.key());
        out += ':';
        dump_into(out, it.value(), decimals);
      }
      out += '}';
      break;
    }
    case V::array: {
      out += '[';
      bool first = true;
      for (const auto& e : j) {
        if (!first) out += ',';
        first = false;
        dump_into(out, e, decimals);
      }
      out += ']';
      break;
    }
    case V::number_float:
      append_number(out, j.get<double>(), decimals);
      break;
    default:
      out += j.dump();
      break;
  }
}

void vec(std::string& out, const double* v, int n, int decimals) {
  out += '[';
  for (int i = 0; i < n; ++i) {
    if (i) out += ',';
    append_number(out, v[i], decimals);
  }
  out += ']';
}

}  // namespace

const char* to_string(LogLevel level) noexcept {
  switch (level) {
    case LogLevel::kFull:
      return "full";
    case LogLevel::kEvents:
      return "events";
    case LogLevel::kNone:
      return "none";
  }
  return "?";
}

std::optional<LogLevel> parse_log_level(std::string_view text) noexcept {
  if (text == "full") return LogLevel::kFull;
  if (text == "events") return LogLevel::kEvents;
  if (text == "none") return LogLevel::kNone;
  return std::nullopt;
}

std::string dump_fixed(const nlohmann::ordered_json& j, int decimals) {
  std::string out;
  dump_into(out, j, decimals);
  return out;
}

void MissionLogWriter::begin(std::int64_t t_ns, const char* type, bool sample) {
  start_ = buf_.size();
  sample_ = sample;
  t_ = t_ns;
  max_t_ = std::max(max_t_, t_ns);
  bool found = false;
  for (auto& [k, n] : counts_) {
    if (k == type) {
      ++n;
      found = true;
      break;
    }
  }
  if (!found) counts_.emplace_back(type, 1);
  buf_ += "{\"t_ns\":";
  char digits[24];
  const auto r = std::to_chars(digits, digits + sizeof digits, t_ns);
  buf_.append(digits, r.ptr);
  buf_ += ",\"type\":\"";
  buf_ += type;
  buf_ += '"';
}

void MissionLogWriter::line(std::int64_t t_ns, const std::string& type,
                            const nlohmann::ordered_json& fields, int decimals) {
  begin(t_ns, type.c_str(), false);
  for (auto it = fields.begin(); it != fields.end(); ++it) {
    buf_ += ',';
    append_string(buf_, it.key());
    buf_ += ':';
    dump_into(buf_, it.value(), decimals);
  }
  buf_ += "}\n";
  end();
}

namespace {
// A name, or JSON null when empty (pose.node, carrier_pose.attached_to).
void append_string_or_null(std::string& out, const std::string& s) {
  if (s.empty()) {
    out += "null";
  } else {
    append_string(out, s);
  }
}
}  // namespace

void MissionLogWriter::pose(std::int64_t t_ns, const std::string& platform, const double pos[3],
                            const double quat[4], const double vel[3], double rotor_rad,
                            const std::string& node) {
  if (!samples_) return;
  begin(t_ns, "pose", true);
  buf_ += ",\"platform\":";
  append_string(buf_, platform);
  buf_ += ",\"pos\":";
  vec(buf_, pos, 3, 3);
  buf_ += ",\"quat\":";
  vec(buf_, quat, 4, 6);
  buf_ += ",\"vel\":";
  vec(buf_, vel, 3, 3);
  buf_ += ",\"rotor\":";
  append_number(buf_, rotor_rad, 4);
  buf_ += ",\"node\":";
  append_string_or_null(buf_, node);
  buf_ += "}\n";
  end();
}

void MissionLogWriter::carrier_pose(std::int64_t t_ns, const std::string& carrier,
                                    const double pos[3], const double quat[4],
                                    const std::string& attached_to) {
  if (!samples_) return;
  begin(t_ns, "carrier_pose", true);
  buf_ += ",\"carrier\":";
  append_string(buf_, carrier);
  buf_ += ",\"pos\":";
  vec(buf_, pos, 3, 3);
  buf_ += ",\"quat\":";
  vec(buf_, quat, 4, 6);
  buf_ += ",\"attached_to\":";
  append_string_or_null(buf_, attached_to);
  buf_ += "}\n";
  end();
}

void MissionLogWriter::end() { entries_.push_back({t_, start_, buf_.size() - start_, sample_}); }

std::string MissionLogWriter::text(bool with_samples) const {
  std::vector<const Entry*> order;
  order.reserve(entries_.size());
  std::size_t bytes = 0;
  for (const auto& e : entries_) {
    if (e.sample && !with_samples) continue;
    order.push_back(&e);
    bytes += e.size;
  }
  // Mostly written in time order already: sort only when needed (stable either way).
  const auto earlier = [](const Entry* a, const Entry* b) { return a->t_ns < b->t_ns; };
  if (!std::is_sorted(order.begin(), order.end(), earlier))
    std::stable_sort(order.begin(), order.end(), earlier);
  std::string out;
  out.reserve(bytes);
  for (const Entry* e : order) out.append(buf_, e->offset, e->size);
  return out;
}

std::size_t MissionLogWriter::count(const std::string& type) const {
  for (const auto& [k, n] : counts_)
    if (k == type) return n;
  return 0;
}

}  // namespace tstsim::scenarios
