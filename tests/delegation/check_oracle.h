#pragma once
// Every distributed consistency check of a run against the centralized STN oracle
// (tst/stn_oracle.h) on the network the platforms hold: same verdict, and when consistent the
// same earliest time of every bounded variable. Shared by the allocator and look-ahead tests.

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <functional>

#include "delegation/allocator.h"
#include "tst/stn_oracle.h"

namespace tstsim::delegation::testing {

/// An `AllocationConfig::on_check` that asserts the above for each check and counts the checks
/// seen in `count`.
inline std::function<void(const CheckObservation&)> oracle_observer(std::uint64_t& count) {
  return [&count](const CheckObservation& obs) {
    ++count;
    const tst::StnResult o = tst::oracle_check(*obs.network);
    ASSERT_EQ(o.consistent, obs.consistent) << "distributed check disagrees with oracle";
    if (!o.consistent) return;
    for (std::size_t v = 1; v < o.earliest.size(); ++v) {
      if (o.earliest[v] == -tst::kUnbounded) continue;
      ASSERT_EQ(o.earliest[v], obs.earliest[v]) << "earliest time of var " << v;
    }
  };
}

}  // namespace tstsim::delegation::testing
