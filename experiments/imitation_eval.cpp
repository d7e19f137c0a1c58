#include "experiments/imitation_eval.h"

#include <cmath>

#include "models/heads/heads_training.h"
#include "models/losses/bce.h"
#include "models/policy/rollout.h"
#include "sim/state.h"

namespace clasp::experiments {

using nlohmann::json;
json ImitationEval::to_json() const {
  json j = {{"episodes", episodes}, {"pairs", pairs}, {"mse", mse}, {"zero_action_mse", zero_mse}};
  if (has_done)
    j["done"] = {{"accuracy", done_accuracy}, {"share_done", done_share}, {"bce", done_bce},
                 {"recall", done_recall}, {"precision", done_precision}};
  return j;
}

ImitationEval evaluate_imitation(const models::ClaspModel& model, const heads::Heads& heads,
                                 const sim::Dataset& data) {
  CLASP_CHECK(!data.episodes.empty(), "imitation eval: no episodes");
  std::vector<std::string> texts;
  for (const auto& e : data.episodes) texts.push_back(e.instruction);
  const auto zl = model.encode_texts(texts);
  ImitationEval ev;
  ev.has_done = heads.config.done.enabled;
  const double threshold = heads.config.done.threshold;
  double se = 0, zero = 0, bce = 0;
  long right = 0, positives = 0, predicted = 0, hits = 0;
  for (size_t i = 0; i < data.episodes.size(); ++i) {
    models::MatF states, actions, pred, logits;
    policy::episode_pairs(data.episodes[i], states, actions);
    models::MatF z(states.rows(), model.embed_dim());
    for (Eigen::Index d = 0; d < z.cols(); ++d) z.col(d).setConstant(zl[i].mean[static_cast<size_t>(d)]);
    typename policy::Policy::Cache cache;
    heads.policy.forward(z, states, pred, cache);
    se += (pred - actions).squaredNorm();
    zero += actions.squaredNorm();
    if (ev.has_done) {
      const models::MatF done = policy::episode_done_labels(data.episodes[i]);
      const models::MatF s0 = states.topRows(1).replicate(states.rows(), 1);
      typename policy::DoneHead::Cache dc;
      heads.done.forward(z, s0, states, logits, dc);
      const models::MatF p = models::sigmoid<float>(logits);
      bce += models::bce_with_logits_loss<float>(logits, done, nullptr) *
             static_cast<double>(done.rows());
      for (Eigen::Index t = 0; t < done.rows(); ++t) {
        const bool truth = done(t, 0) > 0.5f, said = p(t, 0) >= threshold;
        right += truth == said;
        positives += truth;
        predicted += said;
        hits += truth && said;
      }
    }
    ev.pairs += states.rows();
    ev.episodes += 1;
  }
  const double n = static_cast<double>(ev.pairs) * policy::kActionDim;
  ev.mse = se / n;
  ev.zero_mse = zero / n;
  if (ev.has_done) {
    const double m = static_cast<double>(ev.pairs);
    ev.done_accuracy = right / m;
    ev.done_share = positives / m;
    ev.done_bce = bce / m;
    ev.done_recall = positives ? double(hits) / positives : 0;
    ev.done_precision = predicted ? double(hits) / predicted : 0;
  }
  return ev;
}
}  // namespace clasp::experiments
