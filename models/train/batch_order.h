// The order in which an epoch visits the training episodes; consecutive runs of batch_size form
// the contrastive batches. Plain: shuffled. Two options shape what a batch holds:
//   length_buckets k > 0: runs of k * batch_size shuffled episodes are sorted by length and the
//     batches cut from them shuffled again (less padding; but here lengths carry the task, so a
//     batch becomes one family: docs/models.md, run E).
//   hard_negative_group k > 0: the shuffled episodes are cut into groups of k that share the
//     task family and the pushed block, and the groups are shuffled, so a batch holds
//     batch_size / k such groups: its negatives differ from a positive only in the target
//     (anchor block, location, direction), the part of a task the model gets wrong most.
#pragma once

#include <vector>

#include "common/rng.h"
#include "models/train/episode_data.h"

namespace clasp::models {

struct BatchOrderOptions {
  size_t batch_size = 64;
  int length_buckets = 0;
  int hard_negative_group = 0;
};

/// A permutation of 0..data.size()-1. With both options 0 it draws only one shuffle from rng.
std::vector<size_t> epoch_order(const std::vector<PreparedEpisode>& data,
                                const BatchOrderOptions& options, Rng& rng);

}  // namespace clasp::models
