#include "tst/stn_oracle.h"

#include <algorithm>

namespace tstsim::tst {
namespace {

// Distances are exact 128-bit sums; "infinity" is a value no real path reaches.
using Wide = __int128;
constexpr Wide kInf = Wide(1) << 100;

}  // namespace

StnResult oracle_check(const Stn& stn) {
  const std::size_t n = stn.num_variables();
  const std::vector<ConstraintId> ids = stn.active_constraints();
  StnResult result;

  // Floyd-Warshall on the distance graph (edge from -> to, weight w for to - from <= w).
  std::vector<Wide> d(n * n, kInf);
  for (std::size_t i = 0; i < n; ++i) d[i * n + i] = 0;
  for (ConstraintId id : ids) {
    const Constraint& c = stn.constraint(id);
    Wide& e = d[c.from * n + c.to];
    e = std::min<Wide>(e, c.weight);
  }
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = 0; i < n; ++i) {
      if (d[i * n + k] == kInf) continue;
      for (std::size_t j = 0; j < n; ++j) {
        if (d[k * n + j] == kInf) continue;
        d[i * n + j] = std::min(d[i * n + j], d[i * n + k] + d[k * n + j]);
      }
    }
  for (std::size_t i = 0; i < n; ++i) {
    if (d[i * n + i] < 0) result.consistent = false;
  }

  if (result.consistent) {
    result.earliest.assign(n, -kUnbounded);
    result.latest.assign(n, kUnbounded);
    for (std::size_t x = 0; x < n; ++x) {
      if (d[kOrigin * n + x] != kInf) result.latest[x] = static_cast<std::int64_t>(d[x]);
      if (d[x * n + kOrigin] != kInf) result.earliest[x] = static_cast<std::int64_t>(-d[x * n]);
    }
    return result;
  }

  // Witness: textbook Bellman-Ford from a virtual source, n passes; a variable relaxed in the
  // last pass leads, after n predecessor steps, onto a negative cycle.
  std::vector<Wide> dist(n, 0);
  std::vector<ConstraintId> pred(n, -1);
  VarId relaxed = -1;
  for (std::size_t pass = 0; pass < n; ++pass) {
    relaxed = -1;
    for (ConstraintId id : ids) {
      const Constraint& c = stn.constraint(id);
      if (dist[c.from] + c.weight < dist[c.to]) {
        dist[c.to] = dist[c.from] + c.weight;
        pred[c.to] = id;
        relaxed = c.to;
      }
    }
  }
  VarId x = relaxed;
  for (std::size_t i = 0; i < n; ++i) x = stn.constraint(pred[x]).from;
  VarId y = x;
  do {
    result.witness.push_back(pred[y]);
    y = stn.constraint(pred[y]).from;
  } while (y != x);
  std::reverse(result.witness.begin(), result.witness.end());
  return result;
}

bool is_negative_cycle(const Stn& stn, const std::vector<ConstraintId>& witness) {
  if (witness.empty()) return false;
  Wide total = 0;
  for (std::size_t i = 0; i < witness.size(); ++i) {
    if (witness[i] < 0 || static_cast<std::size_t>(witness[i]) >= stn.constraint_capacity()) {
      return false;
    }
    const Constraint& c = stn.constraint(witness[i]);
    const Constraint& next = stn.constraint(witness[(i + 1) % witness.size()]);
    if (c.to != next.from) return false;
    total += c.weight;
  }
  return total < 0;
}

}  // namespace tstsim::tst
