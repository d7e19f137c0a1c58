// Near-miss text negatives for the contrastive batch (beyond the paper). A behaviour's in-batch
// negatives are the other episodes' commands, which seldom name its pushed block, so the CLIP loss
// barely asks the encoders to tell "push the red moon next to the blue cube" from "push the red
// moon to the left of the blue cube" or "push the red moon to the top left corner": the family and
// target confusions that dominate caption and retrieval errors on unseen behaviours. This gives
// each episode commands about its own pushed block that its behaviour did NOT achieve
// (sim::label_describes false at its first and last states): never its own label nor any other
// true description of it, so the one-to-many relation yields no false negative. They are phrased
// in train words only and never name a held-out label combination, so the encoders see nothing of
// the unseen split.
#pragma once

#include <cstdint>
#include <vector>

#include "common/rng.h"
#include "models/clasp_model.h"
#include "sim/episode.h"

namespace clasp::models {

class TextNegatives {
 public:
  /// Tokenises, with `model`'s tokenizer, the train phrasings of every label that is not held out.
  explicit TextNegatives(const ClaspModel& model);

  /// The episode's near misses, as indices into sim::all_labels(): labels about its pushed block,
  /// not held out, not its own, that do not describe it. Empty for an episode with fewer than 2 states.
  std::vector<uint16_t> near_misses(const sim::Episode& episode) const;

  /// Appends `k` texts to `out`, each a uniformly drawn train phrasing of a uniformly drawn near
  /// miss of `near` (with replacement); nothing when `near` is empty.
  void draw(const std::vector<uint16_t>& near, int k, Rng& rng,
            std::vector<std::vector<int>>& out) const;

  /// The draws' random stream for `epoch` of a run seeded `seed` (train.seed): a stream of its
  /// own, so that runs without negatives keep every other draw, and the same in every trainer.
  static Rng epoch_stream(uint64_t seed, int epoch) {
    return Rng::stream(seed + 0x6e65676174697665ull, static_cast<uint64_t>(epoch));
  }

 private:
  std::vector<std::vector<std::vector<int>>> phrasings_;  // per label; empty when held out
};

}  // namespace clasp::models
