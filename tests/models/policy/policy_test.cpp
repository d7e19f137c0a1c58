#include "models/policy/policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "models/optim/adamw.h"
#include "models/policy/rollout.h"
#include "sim/generate.h"
#include "sim/state.h"
#include "sim/tasks.h"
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

// The gradients one loss call accumulated into `params` and wrote to dz, against central
// differences of `loss` (a call that accumulates nothing) in the parameters and z.
void expect_gradients(models::ParamList<double>& params, models::MatD& z, const models::MatD& dz,
                      const std::function<double()>& loss) {
  std::vector<models::MatD> grads;
  for (auto* p : params) grads.push_back(p->grad);
  auto targets = test::param_targets(params);
  for (size_t i = 0; i < params.size(); ++i) targets[i].grad = grads[i].data();
  targets.push_back(test::target("z", z, dz));
  test::GradCheckOptions o;
  o.max_coords = 20;
  const auto res = test::gradcheck(loss, targets, o);
  EXPECT_TRUE(res.ok) << res.worst;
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
  expect_gradients(params, z, dz, [&] { return policy_loss<double>(pi, z, s, a, nullptr); });
}

DoneHeadConfig tiny_done() {
  DoneHeadConfig c;
  c.enabled = true;
  c.z_dim = 4;
  c.state_dim = 6;
  c.hidden = 8;
  c.layers = 4;
  return c;
}

// The done head's BCE on [z, s_0, s_t]: parameters and z.
TEST(DoneHead, GradCheckLoss) {
  Rng rng(21);
  DoneHeadT<double> head("done", tiny_done(), rng);
  models::ParamList<double> params;
  head.collect(params);
  EXPECT_EQ(params.size(), 8u);  // 4 linear layers
  models::MatD z = test::random_matrix(6, 4, 22), s0 = test::random_matrix(6, 6, 25),
               s = test::random_matrix(6, 6, 23), done(6, 1), dz;
  done << 0, 1, 1, 0, 1, 0;
  models::zero_grads(params);
  EXPECT_GT(done_loss<double>(head, z, s0, s, done, &dz), 0.0);
  expect_gradients(params, z, dz, [&] { return done_loss<double>(head, z, s0, s, done, nullptr); });
}

// The two-tower head (rank > 0): BCE gradient in both towers' parameters and z, with and without
// relation features.
TEST(DoneHead, GradCheckTwoTowers) {
  for (const char* features : {"state", "relations"}) {
    DoneHeadConfig c = tiny_done();
    c.state_dim = sim::kStateDim;
    c.features = features;
    c.rank = 3;
    Rng rng(51);
    DoneHeadT<double> head("done", c, rng);
    models::ParamList<double> params;
    head.collect(params);
    EXPECT_EQ(params.size(), 16u);  // 4 linear layers per tower
    models::MatD z = test::random_matrix(5, 4, 52), s0 = test::random_matrix(5, sim::kStateDim, 53),
                 s = test::random_matrix(5, sim::kStateDim, 54), done(5, 1), dz;
    done << 0, 1, 1, 0, 1;
    models::zero_grads(params);
    EXPECT_GT(done_loss<double>(head, z, s0, s, done, &dz), 0.0);
    expect_gradients(params, z, dz, [&] { return done_loss<double>(head, z, s0, s, done, nullptr); });
  }
  DoneHeadConfig bad = tiny_done();
  bad.rank = -1;
  Rng rng(55);
  EXPECT_THROW(DoneHeadT<double>("done", bad, rng), Error);
}

// The start state is an input: the same s_t under another s_0 gets another p(done).
TEST(DoneHead, ReadsTheStartStateAndRejectsBadInput) {
  Rng rng(31);
  DoneHead head("done", tiny_done(), rng);
  const models::MatF z = test::random_matrix(1, 4, 32).cast<float>(),
                     s = test::random_matrix(1, 6, 33).cast<float>(),
                     s0 = test::random_matrix(1, 6, 34).cast<float>();
  const double p = head.probability(z, s0, s);
  EXPECT_GT(p, 0.0);
  EXPECT_LT(p, 1.0);
  EXPECT_NE(p, head.probability(z, s, s));
  models::MatF logits;
  typename DoneHead::Cache c;
  EXPECT_THROW(head.forward(z, models::MatF::Zero(2, 6), s, logits, c), Error);
  EXPECT_THROW(head.forward(z, s0, models::MatF::Zero(1, 5), logits, c), Error);
  EXPECT_THROW(head.probability(models::MatF::Zero(2, 4), models::MatF::Zero(2, 6),
                                models::MatF::Zero(2, 6)),
               Error);
  models::MatF bad = models::MatF::Zero(1, 1);
  bad(0, 0) = 2.0f;  // not a probability
  EXPECT_THROW(done_loss<float>(head, z, s0, s, bad, nullptr), Error);
  EXPECT_THROW(done_loss<float>(head, z, s0, s, models::MatF::Zero(2, 1), nullptr), Error);
  models::MatF nan_state = s;
  nan_state(0, 0) = std::nanf("");
  EXPECT_THROW(head.probability(z, s0, nan_state), Error);
  DoneHeadConfig t = tiny_done();
  t.threshold = 1.0;
  EXPECT_THROW(DoneHead("done", t, rng), Error);
  t.threshold = 0.5;
  t.patience = 0;
  EXPECT_THROW(DoneHead("done", t, rng), Error);
}

// Relation features (done.features "relations"): each block's displacement since s_0, then the
// distance of every pair of blocks at s_t, 0 where a block involved is off the board.
TEST(DoneHead, RelationFeaturesAreDisplacementsAndDistances) {
  constexpr int P = sim::kPerBlockDim;
  models::MatD s0 = models::MatD::Zero(2, sim::kStateDim), s = s0;
  for (int b = 0; b < sim::kNumBlocks; ++b)
    for (int r = 0; r < 2; ++r) {
      s0(r, b * P) = 0.1 * b - 0.3;
      s0(r, b * P + 1) = -0.05 * b;
      s0(r, b * P + 4) = s(r, b * P + 4) = 1;
      s(r, b * P) = s0(r, b * P) + 0.01 * r;
      s(r, b * P + 1) = s0(r, b * P + 1);
    }
  s(1, 0) = 0.5;  // block 0 moved right in row 1
  s(1, 1) = 0.4;  // and up
  for (int k = 0; k < P; ++k) s(1, 2 * P + k) = 0;  // block 2 off the board in row 1
  const models::MatD f = relation_features<double>(s0, s);
  ASSERT_EQ(f.cols(), kRelationDim);
  ASSERT_EQ(kRelationDim, 2 * sim::kNumBlocks + 28);
  EXPECT_DOUBLE_EQ(f(0, 0), 0.0);                   // row 0: nothing moved
  EXPECT_DOUBLE_EQ(f(1, 0), 0.5 - s0(1, 0));        // block 0's dx
  EXPECT_DOUBLE_EQ(f(1, 1), 0.4 - s0(1, 1));        // and dy
  EXPECT_NEAR(f(1, 2), 0.01, 1e-12);                // block 1 moved by 0.01 in row 1
  EXPECT_DOUBLE_EQ(f(1, 4), 0.0);                   // block 2 is off the board
  EXPECT_NEAR(f(0, 2 * sim::kNumBlocks), std::hypot(0.1, 0.05), 1e-12);  // pair (0, 1)
  EXPECT_NEAR(f(1, 2 * sim::kNumBlocks), std::hypot(0.5 - s(1, P), 0.4 - s(1, P + 1)), 1e-12);
  EXPECT_DOUBLE_EQ(f(1, 2 * sim::kNumBlocks + 1), 0.0);  // pair (0, 2): block 2 is gone
  EXPECT_GT(f(0, 2 * sim::kNumBlocks + 1), 0.0);         // but present in row 0
  EXPECT_THROW(relation_features<double>(s0, models::MatD::Zero(1, sim::kStateDim)), Error);
  EXPECT_THROW(relation_features<double>(models::MatD::Zero(2, 6), models::MatD::Zero(2, 6)), Error);

  // A head on them: its BCE gradient (parameters and z), and the features change p(done).
  DoneHeadConfig c = tiny_done();
  c.state_dim = sim::kStateDim;
  c.features = "relations";
  Rng rng(41);
  DoneHeadT<double> head("done", c, rng);
  models::ParamList<double> params;
  head.collect(params);
  EXPECT_EQ(params[0]->value.rows(), 4 + 2 * sim::kStateDim + kRelationDim);  // (in, out) weights
  models::MatD z = test::random_matrix(2, 4, 42), done(2, 1), dz;
  done << 0, 1;
  models::zero_grads(params);
  done_loss<double>(head, z, s0, s, done, &dz);
  expect_gradients(params, z, dz, [&] { return done_loss<double>(head, z, s0, s, done, nullptr); });
  c.features = "pixels";
  EXPECT_THROW(DoneHeadT<double>("done", c, rng), Error);
  c.features = "relations";
  c.state_dim = 6;  // not a state vector
  EXPECT_THROW(DoneHeadT<double>("done", c, rng), Error);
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

// Done labels come from the task's own predicate: 0 until the first success, then 1 (the idle
// steps after success included); an episode that never succeeds has none.
TEST(Rollout, DoneLabelsFollowTheSuccessOracle) {
  sim::GenerateConfig gc;
  gc.episodes = 6;
  gc.seed = 13;
  gc.max_steps = 120;
  const sim::Dataset d = sim::generate_dataset(gc, sim::make_true_state_features);
  int with_done = 0;
  for (const auto& e : d.episodes) {
    const models::MatF done = episode_done_labels(e);
    ASSERT_EQ(done.rows(), e.num_steps());
    const sim::Task task = sim::Task::from_label(e.label, e.states.front());
    int first = -1;
    for (int t = 0; t < e.num_steps() && first < 0; ++t)
      if (task.succeeded(e.states[static_cast<size_t>(t)])) first = t;
    for (int t = 0; t < e.num_steps(); ++t)
      EXPECT_EQ(done(t, 0), first >= 0 && t >= first ? 1.0f : 0.0f) << "episode " << e.id << " step " << t;
    EXPECT_EQ(done(0, 0), 0.0f);  // no task starts solved
    with_done += first >= 0;
    if (e.success) {
      EXPECT_GE(first, 0);
      EXPECT_EQ(done(e.num_steps() - 1, 0), 1.0f);  // the recorded idle steps
    }
  }
  EXPECT_GE(with_done, 4);
}

// The stop rule in closed loop: an oracle that fires from step 5 holds still for patience - 1
// steps and then ends the behaviour; a done head that is sure (bias +20) ends it at once, one that
// is sure of the opposite (bias -20) never; no head and no oracle: the whole budget.
TEST(Rollout, StopRuleHoldsThenEnds) {
  PolicyConfig cfg;
  cfg.z_dim = 4;
  cfg.state_dim = sim::kStateDim;
  cfg.hidden = 16;
  Rng rng(14);
  Policy pi("pi", cfg, rng);
  models::ParamList<float> pp;
  pi.collect(pp);
  pp.back()->value(0, 0) = 0.5f;  // last bias: always act
  pp.back()->value(0, 1) = -0.5f;
  DoneHeadConfig dc;
  dc.enabled = true;
  dc.z_dim = 4;
  dc.state_dim = sim::kStateDim;
  dc.hidden = 16;
  DoneHead head("done", dc, rng);
  models::ParamList<float> dp;
  head.collect(dp);
  sim::World world;
  Rng layout(15);
  const models::MatF z = models::MatF::Zero(1, 4);
  StopRule oracle;
  int calls = 0;
  oracle.oracle = [&calls](const sim::BoardState&) { return ++calls > 5; };  // fires from step 5
  oracle.patience = 3;
  world.reset(layout);
  const auto tr = rollout_policy(world, pi, z, 50, oracle);
  EXPECT_EQ(tr.stopped_at, 7);  // steps 5, 6 hold; step 7 ends it
  ASSERT_EQ(tr.actions.size(), 7u);
  EXPECT_EQ(tr.states.size(), 8u);
  EXPECT_NE(tr.actions[4].x, 0.0);  // acting before the oracle fires
  EXPECT_EQ(tr.actions[5].x, 0.0);  // holding still
  EXPECT_EQ(tr.actions[6].y, 0.0);

  StopRule rule = StopRule::from_head(head);
  EXPECT_EQ(rule.patience, dc.patience);
  rule.patience = 1;
  dp.back()->value(0, 0) = 20.0f;
  world.reset(layout);
  EXPECT_EQ(rollout_policy(world, pi, z, 50, rule).stopped_at, 0);
  dp.back()->value(0, 0) = -20.0f;
  world.reset(layout);
  const auto full = rollout_policy(world, pi, z, 50, rule);
  EXPECT_EQ(full.stopped_at, -1);
  EXPECT_EQ(full.actions.size(), 50u);
  world.reset(layout);
  EXPECT_EQ(rollout_policy(world, pi, z, 20).actions.size(), 20u);  // no rule
  StopRule bad = rule;
  bad.patience = 0;
  EXPECT_THROW(rollout_policy(world, pi, z, 5, bad), Error);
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

  // Imagined on the effector alone, the clone heads for a block as the demonstrator does: the
  // nearest approach shrinks with the steps imagined, starting from the layout's own distance.
  double start_distance = 1e9;
  for (const auto& b : e.states[0].blocks)
    start_distance = std::min(start_distance, sim::distance(b.position, e.states[0].effector));
  const double r0 = imagined_reach(pi, z0, e.states[0], 0);
  const double r10 = imagined_reach(pi, z0, e.states[0], 10);
  const double r30 = imagined_reach(pi, z0, e.states[0], 30);
  EXPECT_DOUBLE_EQ(r0, start_distance);
  EXPECT_LE(r10, r0);
  EXPECT_LE(r30, r10);
  EXPECT_LT(r30, 0.6 * r0) << "the imagined effector does not approach any block";
  EXPECT_THROW(imagined_reach(pi, z0, e.states[0], -1), Error);
  EXPECT_THROW(imagined_reach(pi, models::MatF::Zero(2, 4), e.states[0], 3), Error);
}

}  // namespace
}  // namespace clasp::policy
