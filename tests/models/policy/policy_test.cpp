#include "models/policy/policy.h"

#include <gtest/gtest.h>

#include <cmath>

#include "models/optim/adamw.h"
#include "models/policy/rollout.h"
#include "sim/generate.h"
#include "sim/state.h"
#include "tests/support/gradcheck.h"

namespace clasp::policy {
namespace {

PolicyConfig tiny() {
  PolicyConfig c;
  c.z_dim = 4;
  c.state_dim = 6;
  c.hidden = 8;
  c.layers = 6;
  return c;
}

TEST(Policy, GradCheckLoss) {
  Rng rng(1);
  PolicyT<double> pi("pi", tiny(), rng);
  models::ParamList<double> params;
  pi.collect(params);
  EXPECT_EQ(params.size(), 12u);  // 6 linear layers
  models::MatD z = test::random_matrix(5, 4, 2), s = test::random_matrix(5, 6, 3),
               a = test::random_matrix(5, 2, 4), dz;
  models::zero_grads(params);
  policy_loss(pi, z, s, a, &dz);
  std::vector<models::MatD> grads;
  for (auto* p : params) grads.push_back(p->grad);
  auto targets = test::param_targets(params);
  for (size_t i = 0; i < params.size(); ++i) targets[i].grad = grads[i].data();
  targets.push_back(test::target("z", z, dz));
  auto loss = [&] { return policy_loss<double>(pi, z, s, a, nullptr); };
  test::GradCheckOptions o;
  o.max_coords = 20;
  const auto res = test::gradcheck(loss, targets, o);
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(Policy, RejectsBadInput) {
  Rng rng(5);
  Policy pi("pi", tiny(), rng);
  models::MatF z = models::MatF::Zero(3, 4), s = models::MatF::Zero(3, 6), a;
  typename Policy::Cache c;
  EXPECT_THROW(pi.forward(models::MatF::Zero(2, 4), s, a, c), Error);
  EXPECT_THROW(pi.forward(z, models::MatF::Zero(3, 5), a, c), Error);
  s(0, 0) = std::nanf("");
  EXPECT_THROW(pi.forward(z, s, a, c), Error);
  s.setZero();
  EXPECT_THROW(policy_loss<float>(pi, z, s, models::MatF::Zero(3, 3), nullptr), Error);
  PolicyConfig bad = tiny();
  bad.layers = 1;
  EXPECT_THROW(Policy("pi", bad, rng), Error);
}

TEST(Rollout, UsefulTrajectoryJudgement) {
  sim::World world;
  Rng rng(6);
  world.reset(rng);
  const sim::BoardState start = world.state();
  EXPECT_FALSE(useful_trajectory(start, start));  // nothing moved
  sim::BoardState moved = start;
  moved.blocks[2].position.x += 0.04;
  if (sim::on_board(moved.blocks[2].position)) EXPECT_TRUE(useful_trajectory(start, moved));
  sim::BoardState small = start;
  small.blocks[2].position.x += 0.01;
  EXPECT_FALSE(useful_trajectory(start, small));
  sim::BoardState off = moved;
  off.blocks[5].position = {2.0, 2.0};  // far off the board
  EXPECT_FALSE(useful_trajectory(start, off));
}

TEST(Rollout, RandomExplorationIsSeededAndBounded) {
  sim::World a, b;
  Rng r1(7), r2(7);
  a.reset(r1);
  b.reset(r2);
  Rng x1(8), x2(8);
  const auto ta = rollout_random(a, 30, x1), tb = rollout_random(b, 30, x2);
  ASSERT_EQ(ta.states.size(), 31u);
  ASSERT_EQ(ta.actions.size(), 30u);
  EXPECT_EQ(sim::state_hash(ta.states.back()), sim::state_hash(tb.states.back()));
  for (const auto& act : ta.actions) {
    EXPECT_LE(std::abs(act.x), sim::kOracleMaxStep);
    EXPECT_LE(std::abs(act.y), sim::kOracleMaxStep);
  }
}

// Behaviour cloning on a handful of demonstrations with one fixed z per episode (a stand-in for
// the text sample): the MSE must fall well below that of the zero action, and the cloned policy
// run closed loop from the first episode's start must move the effector the way the demo did.
TEST(Rollout, BehaviourCloningFitsDemonstrationsAndRunsClosedLoop) {
  sim::GenerateConfig gc;
  gc.episodes = 4;
  gc.seed = 11;
  gc.max_steps = 60;
  const sim::Dataset d = sim::generate_dataset(gc, sim::make_true_state_features);
  ASSERT_EQ(d.episodes.size(), 4u);
  PolicyConfig cfg;
  cfg.z_dim = 4;
  cfg.state_dim = sim::kStateDim;
  cfg.hidden = 64;
  Rng rng(12);
  Policy pi("pi", cfg, rng);
  models::MatF states(0, sim::kStateDim), actions(0, 2), z(0, 4);
  for (size_t i = 0; i < d.episodes.size(); ++i) {
    models::MatF s, a;
    episode_pairs(d.episodes[i], s, a);
    const Eigen::Index n0 = states.rows();
    states.conservativeResize(n0 + s.rows(), Eigen::NoChange);
    actions.conservativeResize(n0 + a.rows(), Eigen::NoChange);
    z.conservativeResize(n0 + s.rows(), Eigen::NoChange);
    states.bottomRows(s.rows()) = s;
    actions.bottomRows(a.rows()) = a;
    z.bottomRows(s.rows()).setZero();
    z.bottomRows(s.rows()).col(static_cast<Eigen::Index>(i)).setOnes();  // one-hot task code
  }
  const float zero_loss = actions.squaredNorm() / static_cast<float>(actions.size());
  models::ParamList<float> params;
  pi.collect(params);
  models::AdamW opt({.lr = 2e-3, .weight_decay = 0.0, .clip_norm = 1.0});
  float loss = 0;
  for (int step = 0; step < 400; ++step) {
    models::zero_grads(params);
    loss = policy_loss<float>(pi, z, states, actions, nullptr);
    opt.step(params, 2e-3);
  }
  EXPECT_GT(zero_loss, 0.1f);
  EXPECT_LT(loss, 0.3f * zero_loss);

  const auto& e = d.episodes[0];
  sim::World world(gc.world);
  world.set_state(e.states[0]);
  models::MatF z0 = models::MatF::Zero(1, 4);
  z0(0, 0) = 1;
  const int steps = std::min(10, e.num_steps());
  const auto tr = rollout_policy(world, pi, z0, steps);
  ASSERT_EQ(tr.states.size(), static_cast<size_t>(steps) + 1);
  const sim::Vec2 demo_move{e.states[steps].effector_target.x - e.states[0].effector_target.x,
                            e.states[steps].effector_target.y - e.states[0].effector_target.y};
  const sim::Vec2 our_move{tr.states.back().effector_target.x - tr.states[0].effector_target.x,
                           tr.states.back().effector_target.y - tr.states[0].effector_target.y};
  const double dot = demo_move.x * our_move.x + demo_move.y * our_move.y;
  EXPECT_GT(dot, 0.0) << "closed-loop rollout heads away from the demonstration";
  EXPECT_THROW(rollout_policy(world, pi, models::MatF::Zero(2, 4), 3), Error);
}

}  // namespace
}  // namespace clasp::policy
