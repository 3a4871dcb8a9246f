#include "delegation/payload.h"

#include "common/error.h"

namespace tstsim::delegation::detail {

void put_check_payload(wire::Msg& m, const CheckPayload& p) {
  m.b = static_cast<int>(p.posts.size());
  for (const PostedConstraint& x : p.posts)
    m.ints.insert(m.ints.end(), {x.c.from, x.c.to, x.c.w, x.c.n0, x.c.n1, x.from_owner});
  for (const LabelUpdate& l : p.labels) {
    TSTSIM_DEMAND(l.hops >= 0 && l.tag < 16);
    const std::int64_t hops_tag = static_cast<std::int64_t>(l.hops) * 16 + l.tag;
    m.ints.insert(m.ints.end(), {l.var, l.lb, hops_tag});
  }
}

CheckPayload read_check_payload(const wire::Msg& m) {
  CheckPayload p;
  const auto nposts = static_cast<std::size_t>(m.b);
  TSTSIM_DEMAND(6 * nposts <= m.ints.size());
  for (std::size_t i = 0; i < nposts; ++i) {
    const std::int64_t* c = &m.ints[6 * i];
    p.posts.push_back({{static_cast<int>(c[0]), static_cast<int>(c[1]), c[2],
                        static_cast<int>(c[3]), static_cast<int>(c[4])},
                       static_cast<int>(c[5])});
  }
  for (std::size_t i = 6 * nposts; i + 3 <= m.ints.size(); i += 3) {
    const std::int64_t hops_tag = m.ints[i + 2];
    p.labels.push_back({static_cast<int>(m.ints[i]), m.ints[i + 1], static_cast<int>(hops_tag >> 4),
                        static_cast<std::uint32_t>(hops_tag & 15)});
  }
  return p;
}

void put_schedule(wire::Msg& m, const ScheduleReport& s) {
  for (const NodeTimes& t : s.times) m.ints.insert(m.ints.end(), {t.node, t.ts, t.te});
  m.a = static_cast<int>(s.timeline.size());
  for (int i : s.timeline) m.ints.push_back(i);
  m.value = s.done;
}

ScheduleReport read_schedule(const wire::Msg& m) {
  ScheduleReport s;
  const auto tl_count = static_cast<std::size_t>(m.a);
  TSTSIM_DEMAND(tl_count <= m.ints.size());
  const std::size_t triples = (m.ints.size() - tl_count) / 3;
  for (std::size_t t = 0; t < triples; ++t)
    s.times.push_back({static_cast<int>(m.ints[3 * t]), m.ints[3 * t + 1], m.ints[3 * t + 2]});
  for (std::size_t t = 3 * triples; t < m.ints.size(); ++t)
    s.timeline.push_back(static_cast<int>(m.ints[t]));
  s.done = m.value;
  return s;
}

void put_final_schedule(wire::Msg& m, const FinalSchedule& f) {
  for (std::size_t i = 0; i < f.owner.size(); ++i)
    m.ints.insert(m.ints.end(), {f.owner[i], f.ts[i], f.te[i]});
  for (const FinalSchedule::Line& l : f.lines) {
    m.ints.insert(m.ints.end(), {l.pid, l.done, static_cast<std::int64_t>(l.nodes.size())});
    for (int i : l.nodes) m.ints.push_back(i);
  }
}

FinalSchedule read_final_schedule(const wire::Msg& m, int n) {
  FinalSchedule f;
  TSTSIM_DEMAND(3 * static_cast<std::size_t>(n) <= m.ints.size());
  std::size_t i = 0;
  for (int k = 0; k < n; ++k, i += 3) {
    f.owner.push_back(static_cast<int>(m.ints[i]));
    f.ts.push_back(m.ints[i + 1]);
    f.te.push_back(m.ints[i + 2]);
  }
  while (i < m.ints.size()) {
    FinalSchedule::Line l;
    l.pid = static_cast<int>(m.ints[i]);
    l.done = m.ints[i + 1];
    const auto count = static_cast<std::size_t>(m.ints[i + 2]);
    i += 3;
    for (std::size_t c = 0; c < count; ++c) l.nodes.push_back(static_cast<int>(m.ints[i + c]));
    i += count;
    f.lines.push_back(std::move(l));
  }
  return f;
}

void put_node_change(wire::Msg& m, const NodeChange& c) {
  m.ints.assign(c.nodes.begin(), c.nodes.end());
  for (int p : c.unreachable) m.ints.push_back(p);
  m.b = static_cast<int>(c.unreachable.size());
}

NodeChange read_node_change(const wire::Msg& m) {
  NodeChange c;
  TSTSIM_DEMAND(static_cast<std::size_t>(m.b) <= m.ints.size());
  const std::size_t n_nodes = m.ints.size() - static_cast<std::size_t>(m.b);
  for (std::size_t i = 0; i < m.ints.size(); ++i)
    (i < n_nodes ? c.nodes : c.unreachable).push_back(static_cast<int>(m.ints[i]));
  return c;
}

}  // namespace tstsim::delegation::detail
