#include "models/heads/generation.h"

#include <cmath>
#include <span>

#include "sim/state.h"

namespace clasp::heads {
// cos(z_b of the trajectory, z): the behaviour encoder on its state vectors and actions (metres).
double command_cosine(const models::ClaspModel& model, const policy::Trajectory& tr,
                      const models::MatF& z) {
  const int T = static_cast<int>(tr.actions.size());
  CLASP_CHECK(static_cast<int>(tr.states.size()) == T + 1 && z.rows() == 1 &&
                  z.cols() == model.embed_dim(),
              "alignment: ", tr.states.size(), " states for ", T, " actions, z ", z.rows(), "x",
              z.cols());
  CLASP_CHECK(model.feature_dim() == sim::kStateDim,
              "alignment: the model reads features of width ", model.feature_dim(),
              ", not the true state vectors (", sim::kStateDim, ")");
  std::vector<float> features(static_cast<size_t>(T + 1) * sim::kStateDim), actions;
  for (int t = 0; t <= T; ++t)
    sim::state_vector(tr.states[static_cast<size_t>(t)],
                      std::span<float>(features.data() + static_cast<size_t>(t) * sim::kStateDim,
                                       static_cast<size_t>(sim::kStateDim)));
  for (const auto& a : tr.actions) {
    actions.push_back(static_cast<float>(a.x));
    actions.push_back(static_cast<float>(a.y));
  }
  const auto g = model.encode_behaviour(features, actions, T);
  double dot = 0, nb = 0, nz = 0;
  for (int d = 0; d < z.cols(); ++d) {
    dot += g.mean[static_cast<size_t>(d)] * z(0, d);
    nb += g.mean[static_cast<size_t>(d)] * g.mean[static_cast<size_t>(d)];
    nz += z(0, d) * z(0, d);
  }
  return nb > 0 && nz > 0 ? dot / std::sqrt(nb * nz) : 0.0;
}

bool aligned_with_command(const models::ClaspModel& model, const policy::Trajectory& so_far,
                          const models::MatF& z, double threshold) {
  return !so_far.actions.empty() && command_cosine(model, so_far, z) >= threshold;
}

models::MatF draw_prior_command(const Heads& heads, const sim::BoardState& start, Rng& rng,
                                double temperature, bool normalise, const PriorDrawConfig& rule,
                                int* draws, double* raw_norm) {
  CLASP_CHECK(rule.resample >= 1 && rule.min_action >= 0 && rule.reach_steps >= 0 &&
                  rule.reach_distance > 0,
              "prior draw: resample must be >= 1, min_action and reach_steps >= 0, "
              "reach_distance > 0");
  models::MatF s0(1, sim::kStateDim);
  sim::state_vector(start, std::span<float>(s0.data(), static_cast<size_t>(sim::kStateDim)));
  CLASP_CHECK(!rule.reject_done || heads.config.done.enabled,
              "prior draw: reject_done needs heads with a done head");
  const double threshold = heads.config.done.threshold;
  models::MatF z, a;
  int n = 0;
  while (true) {
    z = heads.prior.sample(s0, rng, temperature);
    ++n;
    if (raw_norm) *raw_norm = z.norm();
    // The text means the policy follows are unit length; a flow sample need not be.
    if (normalise && z.norm() > 0) z /= z.norm();
    if (n >= rule.resample) break;
    bool pass = true;
    if (rule.reject_done) pass = heads.done.probability(z, s0, s0) < threshold;
    if (pass && rule.min_action > 0) {
      typename policy::Policy::Cache cache;
      heads.policy.forward(z, s0, a, cache);
      pass = a.norm() >= rule.min_action;
    }
    if (pass && rule.reach_steps > 0)
      pass = policy::imagined_reach(heads.policy, z, start, rule.reach_steps) <=
             rule.reach_distance;
    if (pass) break;
  }
  if (draws) *draws = n;
  return z;
}
}  // namespace clasp::heads
