// median_time.hpp — the median-of-runs timer that bench_quality and
// bench_refine share (bench_core has its own batch-doubling harness).
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace slicegrasp_bench {

/// Wall time of one call of f, in seconds: the median over `runs` runs
/// (at least 1) of `reps` back-to-back calls (at least 1), each divided by reps.
template <typename F>
double median_seconds(F&& f, int runs, int reps = 1) {
  using Clock = std::chrono::steady_clock;
  if (runs < 1) runs = 1;
  if (reps < 1) reps = 1;
  std::vector<double> t;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = Clock::now();
    for (int k = 0; k < reps; ++k) f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count() / reps);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace slicegrasp_bench
