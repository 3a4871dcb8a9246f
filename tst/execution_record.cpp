#include "tst/execution_record.h"

namespace tstsim::tst {
namespace {

const char* event_kind_text(ExecutionEvent::Kind k) {
  switch (k) {
    case ExecutionEvent::Kind::kAllocated:
      return "allocated";
    case ExecutionEvent::Kind::kStatus:
      return "status";
    case ExecutionEvent::Kind::kError:
      return "error";
    case ExecutionEvent::Kind::kRepair:
      return "repair";
  }
  return "?";
}

}  // namespace

std::string_view to_string(NodeStatus s) {
  switch (s) {
    case NodeStatus::kPending:
      return "pending";
    case NodeStatus::kRunning:
      return "running";
    case NodeStatus::kSucceeded:
      return "succeeded";
    case NodeStatus::kFailed:
      return "failed";
    case NodeStatus::kAborted:
      return "aborted";
    case NodeStatus::kRepaired:
      return "repaired";
  }
  return "?";
}

std::optional<NodeStatus> node_status_from_string(std::string_view text) {
  for (NodeStatus s : {NodeStatus::kPending, NodeStatus::kRunning, NodeStatus::kSucceeded,
                       NodeStatus::kFailed, NodeStatus::kAborted, NodeStatus::kRepaired}) {
    if (text == to_string(s)) return s;
  }
  return std::nullopt;
}

ExecutionRecord::ExecutionRecord(const Tst& tst) {
  for (NodeId n : tst.node_ids()) entries_[n];
}

NodeExecution& ExecutionRecord::at(NodeId n) { return entries_[n]; }

const NodeExecution* ExecutionRecord::find(NodeId n) const {
  auto it = entries_.find(n);
  return it == entries_.end() ? nullptr : &it->second;
}

void ExecutionRecord::allocate(NodeId n, std::string platform, std::int64_t time_ns) {
  NodeExecution& e = at(n);
  e.history.push_back({ExecutionEvent::Kind::kAllocated, time_ns, "allocated to " + platform});
  e.platform = std::move(platform);
}

void ExecutionRecord::deallocate(NodeId n, std::int64_t time_ns) {
  NodeExecution& e = at(n);
  e.history.push_back({ExecutionEvent::Kind::kAllocated, time_ns, "released by " + e.platform});
  e.platform.clear();
  e.planned_ts_ns.reset();
  e.planned_te_ns.reset();
}

void ExecutionRecord::set_planned(NodeId n, std::int64_t ts_ns, std::int64_t te_ns) {
  NodeExecution& e = at(n);
  e.planned_ts_ns = ts_ns;
  e.planned_te_ns = te_ns;
}

void ExecutionRecord::instantiate(NodeId n, std::string param, Param value) {
  at(n).instantiated[std::move(param)] = std::move(value);
}

void ExecutionRecord::set_status(NodeId n, NodeStatus s, std::int64_t time_ns, std::string text) {
  NodeExecution& e = at(n);
  e.status = s;
  if (s == NodeStatus::kRunning) e.actual_ts_ns = time_ns;
  if (s == NodeStatus::kSucceeded || s == NodeStatus::kFailed || s == NodeStatus::kAborted) {
    e.actual_te_ns = time_ns;
  }
  std::string line(to_string(s));
  if (!text.empty()) line += ": " + text;
  e.history.push_back({ExecutionEvent::Kind::kStatus, time_ns, std::move(line)});
}

void ExecutionRecord::note_error(NodeId n, std::int64_t time_ns, std::string text) {
  at(n).history.push_back({ExecutionEvent::Kind::kError, time_ns, std::move(text)});
}

void ExecutionRecord::note_repair(NodeId n, std::int64_t time_ns, std::string text) {
  NodeExecution& e = at(n);
  e.status = NodeStatus::kRepaired;
  e.history.push_back({ExecutionEvent::Kind::kRepair, time_ns, std::move(text)});
}

nlohmann::json ExecutionRecord::to_json(const Tst& tst) const {
  nlohmann::json nodes = nlohmann::json::array();
  for (const auto& [id, e] : entries_) {
    nlohmann::json o;
    o["id"] = id;
    if (tst.contains(id)) o["name"] = tst.node(id).name;
    o["platform"] = e.platform.empty() ? nlohmann::json(nullptr) : nlohmann::json(e.platform);
    o["status"] = std::string(to_string(e.status));
    auto opt = [](const std::optional<std::int64_t>& v) {
      return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
    };
    o["planned_ts_ns"] = opt(e.planned_ts_ns);
    o["planned_te_ns"] = opt(e.planned_te_ns);
    o["actual_ts_ns"] = opt(e.actual_ts_ns);
    o["actual_te_ns"] = opt(e.actual_te_ns);
    nlohmann::json inst = nlohmann::json::object();
    for (const auto& [k, p] : e.instantiated) {
      switch (p.kind) {
        case Param::Kind::kNumber:
          inst[k] = p.number;
          break;
        case Param::Kind::kText:
          inst[k] = p.text;
          break;
        case Param::Kind::kPoint:
          inst[k] = p.point;
          break;
        case Param::Kind::kPolygon: {
          nlohmann::json a = nlohmann::json::array();
          for (const Point2& v : p.polygon) a.push_back({v.x, v.y});
          inst[k] = a;
          break;
        }
        case Param::Kind::kRange:
          inst[k] = {{"min", p.min}, {"max", p.max}};
          break;
        case Param::Kind::kOpen:
          inst[k] = nullptr;
          break;
      }
    }
    o["instantiated"] = inst;
    nlohmann::json hist = nlohmann::json::array();
    for (const ExecutionEvent& ev : e.history) {
      hist.push_back({{"t_ns", ev.time_ns}, {"kind", event_kind_text(ev.kind)}, {"text", ev.text}});
    }
    o["history"] = hist;
    nodes.push_back(o);
  }
  return {{"nodes", nodes}};
}

}  // namespace tstsim::tst
