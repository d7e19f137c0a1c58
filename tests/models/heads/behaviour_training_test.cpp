// The policy's and the done head's training on a frozen encoder (models/heads/behaviour_training.h).
#include "tests/models/heads/tiny_heads.h"

namespace clasp::heads {
using namespace clasp::caption;
using namespace clasp::experiments;
using namespace clasp::heads;
namespace {
TEST(BehaviourTraining, PolicyImitatesOffPathStates) {
  const Fixture f = make_fixture();
  sim::GenerateConfig gc;
  gc.episodes = 60;
  gc.seed = 4;
  gc.max_steps = 80;
  const sim::Dataset train = sim::generate_dataset(gc, sim::make_true_state_features);
  policy::NoisyDemoConfig hc;
  hc.episodes = 60;
  hc.seed = 4;  // the same layouts and commands...
  hc.noise = 0.2;  // ...on perturbed paths
  hc.max_steps = 80;
  const auto held = policy::noisy_demonstrations(hc);
  auto held_out_mse = [&](const heads::Heads& h, double* zero) {
    double se = 0, z0 = 0;
    long n = 0;
    for (const auto& d : held) {
      const auto g = f.model.encode_text(d.instruction);
      models::MatF z(d.states.rows(), f.model.embed_dim()), pred;
      for (Eigen::Index k = 0; k < z.cols(); ++k) z.col(k).setConstant(g.mean[static_cast<size_t>(k)]);
      typename policy::Policy::Cache cache;
      h.policy.forward(z, d.states, pred, cache);
      se += (pred - d.actions).squaredNorm();
      z0 += d.actions.squaredNorm();
      n += d.actions.size();
    }
    *zero = z0 / n;
    return se / n;
  };
  heads::HeadsConfig c = tiny_config();
  c.policy.hidden = 64;
  c.train.lm_steps = 0;
  c.train.beta_caption = 0;
  c.train.prior_steps = 0;
  c.train.policy_steps = 800;
  c.train.policy_batch = 256;
  const auto eps = heads::encode_episodes(f.model, train);
  const std::vector<std::vector<int>> corpus = {{4, 5}};
  const heads::Heads clean = heads::train_heads(c, f.model, eps, corpus, nullptr, false);
  double zero = 0;
  const double clean_mse = held_out_mse(clean, &zero);
  EXPECT_GT(zero, 0.1);
  EXPECT_LT(clean_mse, 0.75 * zero) << "clean " << clean_mse << ", zero action " << zero;

  c.train.dart_episodes = 60;
  c.train.dart_seed = 4;  // the training commands, with noise of another size
  c.train.dart_noise = 0.3;
  const auto noisy = prepare_noisy_episodes(f.model, c.train);
  ASSERT_EQ(noisy.size(), 60u);
  EXPECT_EQ(noisy[0].z_l_mu.cols(), f.model.embed_dim());
  EXPECT_EQ(noisy[0].z_b_mu.size(), 0);
  const heads::Heads dart = heads::train_heads(c, f.model, eps, corpus, nullptr, false);
  const double dart_mse = held_out_mse(dart, &zero);
  EXPECT_LT(dart_mse, 0.8 * clean_mse) << "dart " << dart_mse << ", clean " << clean_mse;
  std::printf("held-out imitation MSE: zero action %.4f, clean %.4f, dart %.4f\n", zero, clean_mse, dart_mse);

  // The command-line evaluation on a dataset: counts every pair; empty data -> Error.
  const auto ev = evaluate_imitation(f.model, dart, train);
  EXPECT_EQ(ev.episodes, 60);
  EXPECT_LT(ev.mse, ev.zero_mse);
  EXPECT_THROW(evaluate_imitation(f.model, dart, sim::Dataset{}), Error);
}

// The done head (a "done" section) trained after the policy. Held out: the training commands on
// perturbed paths (as above) with their own done labels; the head must classify those states
// well above the constant guess. Closed loop in the simulator with the learned head: started on a
// board where the task already holds, the behaviour must end within the stop rule's patience;
// started at the beginning of the task, it must not end before acting.
TEST(BehaviourTraining, DoneHeadClassifiesHeldOutStatesAndStopsAtTheGoal) {
  const Fixture f = make_fixture();
  sim::GenerateConfig gc;
  gc.episodes = 60;
  gc.seed = 4;
  gc.max_steps = 80;
  gc.extra_steps = 10;  // more states after success, as the DART idle steps
  const sim::Dataset train = sim::generate_dataset(gc, sim::make_true_state_features);
  heads::HeadsConfig c = tiny_config();
  c.policy.hidden = 64;
  c.done.enabled = true;
  c.done.hidden = 64;
  c.train.lm_steps = 0;
  c.train.beta_caption = 0;
  c.train.prior_steps = 0;
  c.train.policy_steps = 400;
  c.train.policy_batch = 256;
  c.train.done_steps = 800;
  c.train.done_batch = 256;
  const auto eps = heads::encode_episodes(f.model, train);
  ASSERT_EQ(eps[0].done.rows(), eps[0].states.rows());
  heads::TrainStats st;
  const heads::Heads h = heads::train_heads(c, f.model, eps, {{4, 5}}, &st, false);
  EXPECT_LT(st.done_loss, 0.5 * st.done_loss_first);

  policy::NoisyDemoConfig hc;
  hc.episodes = 60;
  hc.seed = 4;
  hc.noise = 0.2;
  hc.max_steps = 80;
  hc.extra_steps = 10;
  long right = 0, done_states = 0, n = 0;
  for (const auto& d : policy::noisy_demonstrations(hc)) {
    const auto g = f.model.encode_text(d.instruction);
    models::MatF z(d.states.rows(), f.model.embed_dim()), logit;
    for (Eigen::Index k = 0; k < z.cols(); ++k) z.col(k).setConstant(g.mean[static_cast<size_t>(k)]);
    const models::MatF s0 = d.states.topRows(1).replicate(d.states.rows(), 1);
    typename policy::DoneHead::Cache cache;
    h.done.forward(z, s0, d.states, logit, cache);
    for (Eigen::Index t = 0; t < logit.rows(); ++t) {
      right += (logit(t, 0) >= 0) == (d.done(t, 0) > 0.5f);  // p >= 0.5
      done_states += d.done(t, 0) > 0.5f;
      ++n;
    }
  }
  const double accuracy = double(right) / n, share = double(done_states) / n;
  const double constant = std::max(share, 1 - share);
  std::printf("done head, held-out states: accuracy %.3f, constant guess %.3f (%ld states)\n",
              accuracy, constant, n);
  EXPECT_GT(share, 0.15);
  // measured 0.827 against a constant 0.688
  EXPECT_GT(accuracy, constant + 0.35 * (1 - constant)) << "share done " << share;

  policy::StopRule rule = policy::StopRule::from_head(h.done);
  sim::World world(gc.world);
  int at_goal = 0, ended_at_goal = 0, at_start = 0, acted_at_start = 0;
  for (size_t i = 0; i < train.episodes.size(); ++i) {
    const auto& e = train.episodes[i];
    const auto g = f.model.encode_text(e.instruction);
    models::MatF z(1, f.model.embed_dim());
    for (Eigen::Index k = 0; k < z.cols(); ++k) z(0, k) = g.mean[static_cast<size_t>(k)];
    world.set_state(e.states.front());
    rule.start = nullptr;
    ++at_start;
    acted_at_start += policy::rollout_policy(world, h.policy, z, 5, rule).stopped_at < 0;
    if (!e.success) continue;
    world.set_state(e.states.back());  // resuming the behaviour at its goal
    rule.start = &e.states.front();
    ++at_goal;
    const auto tr = policy::rollout_policy(world, h.policy, z, 20, rule);
    ended_at_goal += tr.stopped_at >= 0 && tr.stopped_at < rule.patience + 2;
  }
  std::printf("closed loop: ended at the goal %d/%d, acted at the start %d/%d\n", ended_at_goal,
              at_goal, acted_at_start, at_start);
  ASSERT_GE(at_goal, 30);
  EXPECT_GE(ended_at_goal, 0.8 * at_goal);
  EXPECT_GE(acted_at_start, 0.9 * at_start);

  // The head survives a save/load round trip, and retraining it on the finished heads gives the
  // same head as training it with them (one initialisation stream, one sampling stream).
  const std::string path = ::testing::TempDir() + "/done_heads.aux";
  h.save(path);
  heads::Heads loaded = heads::Heads::load(path);
  ASSERT_TRUE(loaded.config.done.enabled);
  models::MatF zq = models::MatF::Constant(1, f.model.embed_dim(), 0.1f);
  models::MatF sq = eps[0].states.topRows(1);
  EXPECT_EQ(loaded.done.probability(zq, sq, sq), h.done.probability(zq, sq, sq));
  heads::Heads again = heads::Heads::load(path);
  retrain_heads(again, c, "done", f.model, eps, nullptr, false);
  EXPECT_EQ(again.done.probability(zq, sq, sq), h.done.probability(zq, sq, sq));
  std::remove(path.c_str());

  const auto ev = evaluate_imitation(f.model, h, train);
  EXPECT_TRUE(ev.has_done);
  EXPECT_GT(ev.done_accuracy, 0.8);
}

// Caption retrieval (no decoder): every caption is one of the grammar's phrasings, so it parses
// back to a label; the figures are deterministic; no episodes -> Error.
TEST(BehaviourTraining, DoneHeadIsOptional) {
  EXPECT_FALSE(heads::HeadsConfig::from_json({{"policy", {{"hidden", 16}}}}).done.enabled);
  EXPECT_TRUE(heads::HeadsConfig::from_json({{"done", nlohmann::json::object()}}).done.enabled);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"done", {{"threshold", 1.5}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"done", {{"patience", 0}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"done", {{"width", 3}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"done_batch", 0}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"prior", {{"temperature", 0}}}}), Error);
  const Fixture f = make_fixture();
  const heads::HeadsConfig c = tiny_config();
  const heads::Heads h = heads::Heads::create(c, f.model.tokenizer().size(), f.model.embed_dim());
  EXPECT_EQ(h.config.to_json().count("done"), 0u);  // written as before
  GenerationOptions o;
  o.episodes = 3;
  o.horizon = 10;
  o.stop = StopMode::kAuto;
  const auto ev = evaluate_generation(&f.model, &h, o);
  EXPECT_EQ(ev.stopped, 0);
  EXPECT_EQ(ev.steps, 30);
  o.stop = StopMode::kDone;
  EXPECT_THROW(evaluate_generation(&f.model, &h, o), Error);
  EXPECT_THROW(parse_stop_mode("sometimes"), Error);
  o.stop = StopMode::kOracle;  // the diagnostic needs no head
  EXPECT_LE(evaluate_generation(&f.model, &h, o).steps, 30);
  heads::Heads none = h;
  EXPECT_THROW(retrain_heads(none, c, "done", f.model, {}, nullptr, false), Error);  // no "done"
  EXPECT_THROW(retrain_heads(none, c, "mapper", f.model, {}, nullptr, false), Error);
  heads::HeadsConfig joint = c;
  joint.done.enabled = true;
  models::ClaspModel m = f.model;
  EXPECT_THROW(train_joint(m, joint, f.data, JointRun{}, nullptr, nullptr), Error);
}


// Prior draws (PriorDrawConfig): one draw is the flow's sample scaled to unit length; a check no
// sample passes uses every draw, one every sample passes only the first; the done check follows
// the head's threshold; the keys round-trip through JSON (absent: the paper's single draw) and
// bad values are refused.
TEST(BehaviourTraining, DoneHeadRelationFeaturesRoundTrip) {
  EXPECT_EQ(heads::HeadsConfig::from_json({{"done", nlohmann::json::object()}}).done.features, "state");
  EXPECT_EQ(heads::HeadsConfig::from_json({{"done", nlohmann::json::object()}}).to_json()["done"].count(
                "features"),
            0u);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"done", {{"features", "pixels"}}}}), Error);
  const Fixture f = make_fixture();
  heads::HeadsConfig c = tiny_config();
  c.done.enabled = true;
  c.done.features = "relations";
  c.done.rank = 4;  // and two towers
  const heads::Heads h = heads::Heads::create(c, f.model.tokenizer().size(), f.model.embed_dim());
  const std::string path = ::testing::TempDir() + "/relations.aux";
  h.save(path);
  const heads::Heads back = heads::Heads::load(path);
  std::remove(path.c_str());
  EXPECT_EQ(back.config.done.features, "relations");
  EXPECT_EQ(back.config.done.rank, 4);
  const auto eps = heads::encode_episodes(f.model, f.data);
  const models::MatF z = eps[0].z_l_mu, s0 = eps[0].s0, st = eps[0].states.bottomRows(1);
  EXPECT_EQ(back.done.probability(z, s0, st), h.done.probability(z, s0, st));
  heads::HeadsConfig plain = c;
  plain.done.features = "state";
  const heads::Heads p = heads::Heads::create(plain, f.model.tokenizer().size(), f.model.embed_dim());
  EXPECT_NE(p.done.probability(z, s0, st), h.done.probability(z, s0, st));
}

// The encoder's second opinion on a stop (done.align): a demonstration is aligned with its own
// behaviour embedding and not with the opposite direction, an empty behaviour never is; a stop
// rule whose confirmation never holds never stops; the key round-trips and bad values are refused.

}  // namespace
}  // namespace clasp::heads
