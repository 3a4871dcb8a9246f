#include "scenarios/report/mission_log_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "common/json_input.h"

namespace tstsim::scenarios {
namespace {

void append_number(std::string& out, double v, int decimals) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  out += s;
}

void append_string(std::string& out, const std::string& s) { out += nlohmann::json(s).dump(); }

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

std::string dump_fixed(const nlohmann::ordered_json& j, int decimals) {
  std::string out;
  dump_into(out, j, decimals);
  return out;
}

void MissionLogWriter::begin(std::int64_t t_ns, const char* type) {
  text_.clear();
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
  text_ += "{\"t_ns\":";
  text_ += std::to_string(t_ns);
  text_ += ",\"type\":\"";
  text_ += type;
  text_ += '"';
}

void MissionLogWriter::line(std::int64_t t_ns, const std::string& type,
                            const nlohmann::ordered_json& fields, int decimals) {
  begin(t_ns, type.c_str());
  for (auto it = fields.begin(); it != fields.end(); ++it) {
    text_ += ',';
    append_string(text_, it.key());
    text_ += ':';
    dump_into(text_, it.value(), decimals);
  }
  text_ += "}\n";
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
  begin(t_ns, "pose");
  text_ += ",\"platform\":";
  append_string(text_, platform);
  text_ += ",\"pos\":";
  vec(text_, pos, 3, 3);
  text_ += ",\"quat\":";
  vec(text_, quat, 4, 6);
  text_ += ",\"vel\":";
  vec(text_, vel, 3, 3);
  text_ += ",\"rotor\":";
  append_number(text_, rotor_rad, 4);
  text_ += ",\"node\":";
  append_string_or_null(text_, node);
  text_ += "}\n";
  end();
}

void MissionLogWriter::carrier_pose(std::int64_t t_ns, const std::string& carrier,
                                    const double pos[3], const double quat[4],
                                    const std::string& attached_to) {
  begin(t_ns, "carrier_pose");
  text_ += ",\"carrier\":";
  append_string(text_, carrier);
  text_ += ",\"pos\":";
  vec(text_, pos, 3, 3);
  text_ += ",\"quat\":";
  vec(text_, quat, 4, 6);
  text_ += ",\"attached_to\":";
  append_string_or_null(text_, attached_to);
  text_ += "}\n";
  end();
}

void MissionLogWriter::end() {
  entries_.push_back({t_, std::move(text_)});
  text_.clear();
}

std::string MissionLogWriter::text() const {
  std::vector<const Entry*> order;
  order.reserve(entries_.size());
  std::size_t bytes = 0;
  for (const auto& e : entries_) {
    order.push_back(&e);
    bytes += e.text.size();
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const Entry* a, const Entry* b) { return a->t_ns < b->t_ns; });
  std::string out;
  out.reserve(bytes);
  for (const Entry* e : order) out += e->text;
  return out;
}

std::size_t MissionLogWriter::count(const std::string& type) const {
  for (const auto& [k, n] : counts_)
    if (k == type) return n;
  return 0;
}

}  // namespace tstsim::scenarios
