// A bounded min-heap of (key, row) keeping the k best entries under the total order "larger key,
// then smaller row": the partial top-k fused into every scan. Because ties are broken by row, the
// result does not depend on the order rows arrive in (threads take blocks dynamically).
// threshold() is the key a candidate must reach once the heap is full.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace clasp::index {

class TopK {
 public:
  explicit TopK(size_t k = 0) : k_(k) { heap_.reserve(k); }

  float threshold() const { return full() ? heap_.front().first : -std::numeric_limits<float>::infinity(); }
  bool full() const { return heap_.size() >= k_; }
  size_t size() const { return heap_.size(); }

  /// Inserts (key, row) if it beats the worst kept entry (equal keys: the smaller row wins).
  void push(float key, uint32_t row) {
    if (!full()) {
      heap_.emplace_back(key, row);
      std::push_heap(heap_.begin(), heap_.end(), cmp);
    } else if (cmp({key, row}, heap_.front())) {
      std::pop_heap(heap_.begin(), heap_.end(), cmp);
      heap_.back() = {key, row};
      std::push_heap(heap_.begin(), heap_.end(), cmp);
    }
  }
  void merge(const TopK& other) {
    for (const auto& e : other.heap_) push(e.first, e.second);
  }
  /// Best first; ties broken by row for determinism.
  std::vector<std::pair<float, uint32_t>> sorted() const {
    auto v = heap_;
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    return v;
  }

 private:
  // "a is better than b": the heap's front is the worst kept entry.
  static bool cmp(const std::pair<float, uint32_t>& a, const std::pair<float, uint32_t>& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  }
  size_t k_;
  std::vector<std::pair<float, uint32_t>> heap_;
};

}  // namespace clasp::index
