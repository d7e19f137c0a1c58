// What the distributional heads' sigmas are and what they cost at retrieval, on one split:
//   per tower: the per-dimension sigma (mean over items and dimensions, and its spread across
//   items), the noise norm ||sigma|| = sqrt(sum_d sigma_d^2) beside the unit-length mean;
//   the logit noise: how far one reparameterised sample per side moves a CLIP logit
//   (z_t . z_b - mu_t . mu_b) / temperature, over all (text, behaviour) pairs of the split,
//   against the margin it has to beat (positive logit minus the best negative, means only);
//   whether sigma means anything: the mean noise norm of queries retrieved right at rank 1 on
//   the whole split (means, ip) against those retrieved wrong, per direction. A sigma that
//   carries uncertainty is larger on the misses.
#pragma once

#include <cstdint>

#include <nlohmann/json_fwd.hpp>

#include "models/eval/retrieval.h"

namespace clasp::models {

struct TowerSigma {
  double sigma_mean = 0;        // mean of sigma over items and dimensions
  double sigma_item_cv = 0;     // std / mean of the per-item mean sigma across items
  double noise_norm_mean = 0;   // mean over items of ||sigma||
  double noise_norm_min = 0, noise_norm_max = 0;
  double noise_norm_hit = 0;    // mean ||sigma|| of this tower's queries right at rank 1
  double noise_norm_miss = 0;   // ... and wrong (0 when there is none)
  int hits = 0, misses = 0;     // whole split, strict, ip on the means
};

struct SigmaStats {
  int items = 0;
  double temperature = 0;
  TowerSigma text, behaviour;   // queries: text -> behaviour, behaviour -> text
  double logit_noise_std = 0;   // std over pairs and samples of the sampled-minus-mean logit
  double margin_median = 0;     // median over text queries of (positive - best negative) logit
  nlohmann::json to_json() const;
};

/// `samples` draws of one sample per item (seeded); temperature > 0 scales the logits.
SigmaStats sigma_stats(const SplitEmbeddings& e, double temperature, int samples, uint64_t seed);

}  // namespace clasp::models
