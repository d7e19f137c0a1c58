#include "models/train/batch_order.h"

#include <algorithm>
#include <numeric>

#include "common/error.h"

namespace clasp::models {

namespace {
// Sorts runs of buckets * bs episodes by length and shuffles the batches cut from them.
std::vector<size_t> length_bucketed(std::vector<size_t> order,
                                    const std::vector<PreparedEpisode>& data, size_t bs,
                                    int buckets, Rng& rng) {
  const size_t run = bs * static_cast<size_t>(buckets);
  for (size_t s = 0; s < order.size(); s += run) {
    const auto end = order.begin() + static_cast<std::ptrdiff_t>(std::min(order.size(), s + run));
    std::stable_sort(order.begin() + static_cast<std::ptrdiff_t>(s), end, [&](size_t a, size_t b) {
      return data[a].steps.rows() < data[b].steps.rows();
    });
  }
  std::vector<size_t> batches(order.size() / bs);
  std::iota(batches.begin(), batches.end(), size_t{0});
  rng.shuffle(batches);
  std::vector<size_t> out;
  out.reserve(order.size());
  for (size_t b : batches)
    out.insert(out.end(), order.begin() + static_cast<std::ptrdiff_t>(b * bs),
               order.begin() + static_cast<std::ptrdiff_t>((b + 1) * bs));
  // The tail that fills no batch keeps its place at the end (the trainer drops it).
  out.insert(out.end(), order.begin() + static_cast<std::ptrdiff_t>(batches.size() * bs),
             order.end());
  return out;
}

// Groups of k shuffled episodes sharing (family, pushed block), in shuffled group order.
std::vector<size_t> hard_negative_grouped(const std::vector<size_t>& order,
                                          const std::vector<PreparedEpisode>& data, int k,
                                          Rng& rng) {
  constexpr int kBlockSlots = sim::kNumBlocks + 1;  // pushed block -1..7
  std::vector<std::vector<size_t>> by_task(sim::kNumTaskFamilies * kBlockSlots);
  for (size_t i : order) {
    const sim::SemanticLabel& l = data[i].label;
    by_task[static_cast<size_t>(l.family) * kBlockSlots + static_cast<size_t>(l.block + 1)]
        .push_back(i);
  }
  std::vector<std::vector<size_t>> groups;
  for (const auto& task : by_task)
    for (size_t s = 0; s < task.size(); s += static_cast<size_t>(k))
      groups.emplace_back(task.begin() + static_cast<std::ptrdiff_t>(s),
                          task.begin() + static_cast<std::ptrdiff_t>(
                                             std::min(task.size(), s + static_cast<size_t>(k))));
  rng.shuffle(groups);
  std::vector<size_t> out;
  out.reserve(order.size());
  for (const auto& g : groups) out.insert(out.end(), g.begin(), g.end());
  return out;
}
}  // namespace

std::vector<size_t> epoch_order(const std::vector<PreparedEpisode>& data,
                                const BatchOrderOptions& o, Rng& rng) {
  CLASP_CHECK(o.batch_size >= 1 && o.length_buckets >= 0 && o.hard_negative_group >= 0,
              "epoch_order: bad options");
  CLASP_CHECK(o.length_buckets == 0 || o.hard_negative_group == 0,
              "epoch_order: length_buckets and hard_negative_group cannot be combined");
  std::vector<size_t> order(data.size());
  std::iota(order.begin(), order.end(), size_t{0});
  rng.shuffle(order);
  if (o.length_buckets > 0) return length_bucketed(std::move(order), data, o.batch_size,
                                                   o.length_buckets, rng);
  if (o.hard_negative_group > 0) return hard_negative_grouped(order, data, o.hard_negative_group,
                                                              rng);
  return order;
}

}  // namespace clasp::models
