// The mean and sample standard deviation of one figure over training (or evaluation) seeds, as
// every results table reports it.
#pragma once

#include <cmath>
#include <vector>

namespace clasp::experiments {

struct SeedStats {
  double mean = 0, sd = 0;  // sd: sample (n - 1); 0 for fewer than two values
};

inline SeedStats seed_stats(const std::vector<double>& v) {
  SeedStats s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  if (v.size() < 2) return s;
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
  return s;
}

}  // namespace clasp::experiments
