// The policy's and the done head's open-loop imitation of held-out demonstrations.
#pragma once

#include <nlohmann/json.hpp>

#include "models/clasp_model.h"
#include "models/heads/heads.h"
#include "sim/episode_io.h"

namespace clasp::experiments {
/// The policy's open-loop imitation error on demonstrations (held-out ones: another split or
/// seed): the mean squared error of pi(z, s_t), z the mean text embedding of the instruction (as
/// in text-conditioned generation), against the demonstrator's normalised actions at every step;
/// zero_mse is that of the zero action, the reference a policy must beat. With a done head, also
/// its classification of every state (p(done) >= the done head's threshold against
/// policy::episode_done_labels) and the share of done states (a constant guess's reference).
struct ImitationEval {
  int episodes = 0;
  long pairs = 0;
  double mse = 0, zero_mse = 0;
  bool has_done = false;
  double done_accuracy = 0, done_share = 0, done_bce = 0;
  double done_recall = 0, done_precision = 0;  // of the "done" class
  nlohmann::json to_json() const;
};
ImitationEval evaluate_imitation(const models::ClaspModel& model, const heads::Heads& heads,
                                 const sim::Dataset& data);

}  // namespace clasp::experiments
