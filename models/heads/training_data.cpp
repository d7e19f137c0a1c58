#include "models/heads/training_data.h"

#include <span>

#include "models/heads/training_support.h"
#include "models/policy/rollout.h"
#include "models/train/episode_data.h"
#include "sim/state.h"

namespace clasp::heads {

using internal::row_of;
std::vector<EncodedEpisode> encode_episodes(const models::ClaspModel& model,
                                             const sim::Dataset& data) {
  std::vector<EncodedEpisode> out;
  std::vector<std::string> texts;
  for (const auto& e : data.episodes) texts.push_back(e.instruction);
  const auto zb = models::encode_dataset_behaviours(model, data);
  const auto zl = model.encode_texts(texts);
  for (size_t i = 0; i < data.episodes.size(); ++i) {
    const auto& e = data.episodes[i];
    EncodedEpisode a;
    a.z_b_mu = row_of(zb[i].mean);
    a.z_b_sigma = row_of(zb[i].sigma);
    a.z_l_mu = row_of(zl[i].mean);
    a.z_l_sigma = row_of(zl[i].sigma);
    a.caption = model.tokenizer().encode(e.instruction, false, false);
    a.label = e.label;
    a.s0.resize(1, sim::kStateDim);
    sim::state_vector(e.states.front(),
                      std::span<float>(a.s0.data(), static_cast<size_t>(sim::kStateDim)));
    policy::episode_pairs(e, a.states, a.actions);
    a.done = policy::episode_done_labels(e);
    out.push_back(std::move(a));
  }
  return out;
}
}  // namespace clasp::heads
