// Service-time percentiles over a sliding window of the most recent requests (for status/health).
#pragma once

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <vector>

namespace clasp::server {

class LatencyStats {
 public:
  explicit LatencyStats(size_t window = 1024) : ring_(window, 0) {}

  /// Records one service time in microseconds.
  void record(uint64_t us) {
    std::lock_guard lock(mu_);
    ring_[next_ % ring_.size()] = us;
    ++next_;
  }
  /// The q-quantile (0..1) of the window, 0 when empty.
  double quantile(double q) const {
    std::vector<uint64_t> v;
    {
      std::lock_guard lock(mu_);
      v.assign(ring_.begin(), ring_.begin() + static_cast<long>(std::min<uint64_t>(next_, ring_.size())));
    }
    if (v.empty()) return 0;
    const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(i), v.end());
    return static_cast<double>(v[i]);
  }

 private:
  mutable std::mutex mu_;
  std::vector<uint64_t> ring_;
  uint64_t next_ = 0;
};

}  // namespace clasp::server
