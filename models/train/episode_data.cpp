#include "models/train/episode_data.h"

#include "models/train/text_negatives.h"

namespace clasp::models {

std::vector<float> flat_actions(const sim::Episode& e) {
  std::vector<float> a;
  a.reserve(e.actions.size() * 2);
  for (const auto& v : e.actions) {
    a.push_back(static_cast<float>(v.x));
    a.push_back(static_cast<float>(v.y));
  }
  return a;
}

std::vector<PreparedEpisode> prepare_episodes(const ClaspModel& model, const sim::Dataset& data,
                                              bool successful_only) {
  std::vector<PreparedEpisode> out;
  std::vector<const sim::Episode*> kept;
  out.reserve(data.episodes.size());
  for (const auto& e : data.episodes) {
    if (successful_only && !e.success) continue;
    kept.push_back(&e);
    CLASP_CHECK(e.feature_dim == model.feature_dim(), "episode ", e.id, " has feature_dim ",
                e.feature_dim, " but the model expects ", model.feature_dim());
    PreparedEpisode p;
    const auto actions = flat_actions(e);
    p.steps = model.step_rows(e.features, actions, e.num_steps());
    p.instruction = e.instruction;
    for (const auto& ph : e.phrasings) p.phrasings.push_back(model.tokens(ph));
    if (p.phrasings.empty()) p.phrasings.push_back(model.tokens(e.instruction));
    p.label = e.label;
    out.push_back(std::move(p));
  }
  if (model.config().train.text_negatives > 0) {
    const TextNegatives negatives(model);
    // ~150 oracle checks per episode: spread over the training threads.
#pragma omp parallel for schedule(dynamic, 256)
    for (size_t i = 0; i < out.size(); ++i) out[i].near_misses = negatives.near_misses(*kept[i]);
  }
  return out;
}

std::vector<GaussianEmbedding> encode_dataset_behaviours(const ClaspModel& model,
                                                         const sim::Dataset& data) {
  std::vector<std::vector<float>> actions(data.episodes.size());
  std::vector<BehaviourInput> inputs;
  inputs.reserve(data.episodes.size());
  for (size_t i = 0; i < data.episodes.size(); ++i) {
    const auto& e = data.episodes[i];
    CLASP_CHECK(e.feature_dim == model.feature_dim(), "episode ", e.id, " has feature_dim ",
                e.feature_dim, " but the model expects ", model.feature_dim());
    actions[i] = flat_actions(e);
    inputs.push_back({e.features, actions[i], e.num_steps()});
  }
  return model.encode_behaviours(inputs);
}

std::vector<std::string> all_phrasings(const sim::Dataset& data) {
  std::vector<std::string> out;
  for (const auto& e : data.episodes) {
    out.push_back(e.instruction);
    out.insert(out.end(), e.phrasings.begin(), e.phrasings.end());
  }
  return out;
}

}  // namespace clasp::models
