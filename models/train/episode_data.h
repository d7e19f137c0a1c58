// Episodes turned into model inputs once: the step rows of each trajectory, the token ids of
// every phrasing, the instruction and the semantic label.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "models/clasp_model.h"
#include "sim/episode_io.h"

namespace clasp::models {

struct PreparedEpisode {
  MatF steps;                                // (T+1, ClaspConfig::behaviour_row_width)
  std::vector<std::vector<int>> phrasings;   // token ids of every phrasing
  std::string instruction;                   // the episode's own text
  sim::SemanticLabel label;
  // Indices into sim::all_labels() of the near-miss commands (TextNegatives::near_misses); filled
  // only for a model whose train.text_negatives > 0.
  std::vector<uint16_t> near_misses;
};

/// Actions of an episode as a flat T x 2 float array (metres).
std::vector<float> flat_actions(const sim::Episode& e);
/// Prepares every episode for `model` (feature width checked; bad episodes -> clasp::Error).
/// With `successful_only`, failed demonstrations are left out: their instruction names a task the
/// behaviour did not achieve, so as a training pair it is mislabelled (and it runs to the step
/// limit, padding its whole batch to 200 rows). For a model trained with text negatives
/// (train.text_negatives > 0) each episode's near misses are listed too.
std::vector<PreparedEpisode> prepare_episodes(const ClaspModel& model, const sim::Dataset& data,
                                              bool successful_only = false);
/// The behaviour embedding of every episode of `data`, in order (feature width checked).
std::vector<GaussianEmbedding> encode_dataset_behaviours(const ClaspModel& model,
                                                         const sim::Dataset& data);
/// Every phrasing in the dataset (the tokenizer's training corpus).
std::vector<std::string> all_phrasings(const sim::Dataset& data);

}  // namespace clasp::models
