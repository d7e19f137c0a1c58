// Prior-driven generation's draws and stop rules (models/heads/generation.h).
#include "tests/models/heads/tiny_heads.h"

namespace clasp::heads {
using namespace clasp::caption;
using namespace clasp::experiments;
using namespace clasp::heads;
namespace {
TEST(Generation, PriorDrawsRedrawUnderTheirChecks) {
  const Fixture f = make_fixture();
  heads::HeadsConfig c = tiny_config();
  c.done.enabled = true;
  const heads::Heads h = heads::Heads::create(c, f.model.tokenizer().size(), f.model.embed_dim());
  const auto eps = heads::encode_episodes(f.model, f.data);
  const models::MatF& s0 = eps[0].s0;
  const sim::BoardState& start = f.data.episodes[0].states.front();
  PriorDrawConfig rule;
  int draws = 0;
  double raw = 0;
  Rng a(7), b(7);
  const models::MatF z = draw_prior_command(h, start, a, 1.0, true, rule, &draws, &raw);
  const models::MatF ref = h.prior.sample(s0, b, 1.0);
  EXPECT_EQ(draws, 1);
  EXPECT_NEAR(raw, ref.norm(), 1e-5);
  EXPECT_NEAR(z.norm(), 1.0, 1e-5);
  EXPECT_LT((z - ref / ref.norm()).cwiseAbs().maxCoeff(), 1e-6);

  rule.resample = 6;
  rule.min_action = 10.0;  // no normalised first action is this long
  draw_prior_command(h, start, a, 1.0, true, rule, &draws);
  EXPECT_EQ(draws, 6);
  rule.min_action = 1e-9;  // every one is
  draw_prior_command(h, start, a, 1.0, true, rule, &draws);
  EXPECT_EQ(draws, 1);
  rule.min_action = 0;
  rule.reach_steps = 3;
  rule.reach_distance = 1e-6;  // no effector gets this close to a block centre
  draw_prior_command(h, start, a, 1.0, true, rule, &draws);
  EXPECT_EQ(draws, 6);
  rule.reach_distance = 1.0;  // every block on the board is this near
  draw_prior_command(h, start, a, 1.0, true, rule, &draws);
  EXPECT_EQ(draws, 1);
  rule.reach_steps = 0;
  rule.reject_done = true;
  heads::Heads strict = h;
  strict.config.done.threshold = 1e-9;  // the head calls every sample done: all redrawn
  draw_prior_command(strict, start, a, 1.0, true, rule, &draws);
  EXPECT_EQ(draws, 6);
  strict.config.done.threshold = 1 - 1e-9;  // and none
  draw_prior_command(strict, start, a, 1.0, true, rule, &draws);
  EXPECT_EQ(draws, 1);
  heads::Heads headless =
      heads::Heads::create(tiny_config(), f.model.tokenizer().size(), f.model.embed_dim());
  EXPECT_THROW(draw_prior_command(headless, start, a, 1.0, true, rule), Error);
  rule.resample = 0;
  EXPECT_THROW(draw_prior_command(h, start, a, 1.0, true, rule), Error);

  const heads::HeadsConfig old = heads::HeadsConfig::from_json({{"prior", {{"hidden", 16}}}});
  EXPECT_EQ(old.prior_draw.resample, 1);
  EXPECT_FALSE(old.prior_draw.reject_done);
  EXPECT_EQ(old.to_json()["prior"].count("resample"), 0u);  // written as before
  const heads::HeadsConfig on = heads::HeadsConfig::from_json(
      {{"prior", {{"resample", 8}, {"reject_done", true}, {"min_action", 0.3}}},
       {"done", nlohmann::json::object()}});
  const heads::HeadsConfig back = heads::HeadsConfig::from_json(on.to_json());
  EXPECT_EQ(back.prior_draw.resample, 8);
  EXPECT_TRUE(back.prior_draw.reject_done);
  EXPECT_DOUBLE_EQ(back.prior_draw.min_action, 0.3);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"prior", {{"resample", 0}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"prior", {{"min_action", -1.0}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"prior", {{"reject_done", true}}}}), Error);  // no done head

  // A standardised prior trains through the heads' stage (its NLL falls) and round-trips.
  heads::HeadsConfig sc = tiny_config();
  sc.prior.standardise = true;
  sc.train.prior_z = "text";
  heads::Heads sh = heads::Heads::create(sc, f.model.tokenizer().size(), f.model.embed_dim());
  heads::TrainStats st;
  train_prior(sh, f.model.distributional(), eps, &st, false);
  EXPECT_LT(st.prior_nll, st.prior_nll_first);
  const std::string path = ::testing::TempDir() + "/standardised.aux";
  sh.save(path);
  const heads::Heads sb = heads::Heads::load(path);
  EXPECT_TRUE(sb.config.prior.standardise);
  EXPECT_EQ(sb.prior.log_prob(eps[1].z_l_mu, eps[1].s0)(0),
            sh.prior.log_prob(eps[1].z_l_mu, eps[1].s0)(0));
  std::remove(path.c_str());

  // Generation with resampling counts its draws; without, one per episode.
  GenerationOptions o;
  o.mode = GenerationMode::kPrior;
  o.episodes = 4;
  o.horizon = 5;
  EXPECT_EQ(evaluate_generation(&f.model, &h, o).prior_draws, 4);
  o.prior_resample = 3;
  o.prior_min_action = 10.0;
  EXPECT_EQ(evaluate_generation(&f.model, &h, o).prior_draws, 12);
}

// Prior-driven behaviours' own budget and stop (PriorRolloutConfig): prior.horizon caps the
// prior's rollouts and not the text-conditioned ones, prior.stop_threshold / stop_patience replace
// the done section's for the prior only; the keys round-trip, are written only when set, and bad
// values are refused.
TEST(Generation, PriorRolloutHasItsOwnBudgetAndStop) {
  const heads::HeadsConfig old = heads::HeadsConfig::from_json({{"prior", {{"hidden", 16}}}});
  EXPECT_FALSE(old.prior_rollout.any());
  EXPECT_EQ(old.to_json()["prior"].count("horizon"), 0u);  // written as before
  const heads::HeadsConfig on = heads::HeadsConfig::from_json(
      {{"prior", {{"horizon", 25}, {"stop_threshold", 0.3}, {"stop_patience", 4}}},
       {"done", nlohmann::json::object()}});
  const heads::HeadsConfig back = heads::HeadsConfig::from_json(on.to_json());
  EXPECT_EQ(back.prior_rollout.horizon, 25);
  EXPECT_DOUBLE_EQ(back.prior_rollout.stop_threshold, 0.3);
  EXPECT_EQ(back.prior_rollout.stop_patience, 4);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"prior", {{"horizon", -1}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"prior", {{"stop_threshold", 1.0}}},
                                     {"done", nlohmann::json::object()}}),
               Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"prior", {{"stop_patience", -2}}},
                                     {"done", nlohmann::json::object()}}),
               Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"prior", {{"stop_threshold", 0.3}}}}), Error);  // no head

  const Fixture f = make_fixture();
  heads::HeadsConfig c = tiny_config();
  c.prior_rollout.horizon = 4;
  heads::Heads h = heads::Heads::create(c, f.model.tokenizer().size(), f.model.embed_dim());
  GenerationOptions o;
  o.episodes = 5;
  o.horizon = 12;
  o.mode = GenerationMode::kPrior;
  EXPECT_EQ(evaluate_generation(&f.model, &h, o).steps, 5 * 4);  // no done head: the budget
  o.prior_horizon = 0;  // the evaluation's horizon instead
  EXPECT_EQ(evaluate_generation(&f.model, &h, o).steps, 5 * 12);
  o.prior_horizon = 20;  // never beyond it
  EXPECT_EQ(evaluate_generation(&f.model, &h, o).steps, 5 * 12);
  o.prior_horizon = -1;
  o.mode = GenerationMode::kText;
  EXPECT_EQ(evaluate_generation(&f.model, &h, o).steps, 5 * 12);

  c.prior_rollout.horizon = 0;
  c.done.enabled = true;
  c.done.threshold = 1 - 1e-9;  // the done section's rule never fires
  c.done.patience = 1;
  c.prior_rollout.stop_threshold = 1e-9;  // the prior's always does, at once
  h = heads::Heads::create(c, f.model.tokenizer().size(), f.model.embed_dim());
  const auto text = evaluate_generation(&f.model, &h, o);
  EXPECT_EQ(text.stopped, 0);
  EXPECT_EQ(text.steps, 5 * 12);
  o.mode = GenerationMode::kPrior;
  const auto prior = evaluate_generation(&f.model, &h, o);
  EXPECT_EQ(prior.stopped, 5);
  EXPECT_EQ(prior.steps, 0);
  o.stop_threshold = 1 - 1e-9;  // the command line overrides both
  EXPECT_EQ(evaluate_generation(&f.model, &h, o).stopped, 0);
}

// The done head on relation features (done.features "relations") and as two towers (done.rank)
// is built, saved and loaded with them; configs without the key keep the state-only head and are written as before.
TEST(Generation, StopAlignmentAsksTheBehaviourEncoder) {
  const Fixture f = make_fixture();
  const auto zb = models::encode_dataset_behaviours(f.model, f.data);
  const sim::Episode& e = f.data.episodes[0];
  policy::Trajectory tr;
  tr.states = e.states;
  tr.actions = e.actions;
  models::MatF z(1, f.model.embed_dim());
  for (int d = 0; d < z.cols(); ++d) z(0, d) = zb[0].mean[static_cast<size_t>(d)];
  EXPECT_TRUE(aligned_with_command(f.model, tr, z, 0.999));
  EXPECT_FALSE(aligned_with_command(f.model, tr, -z, 0.01));
  policy::Trajectory empty;
  empty.states = {e.states.front()};
  EXPECT_FALSE(aligned_with_command(f.model, empty, z, 0.01));
  tr.actions.pop_back();  // states and actions disagree
  EXPECT_THROW(aligned_with_command(f.model, tr, z, 0.5), Error);

  heads::HeadsConfig c = tiny_config();
  c.done.enabled = true;
  c.done.threshold = 1e-9;  // the head alone would stop every behaviour at once
  c.done.patience = 1;
  const heads::Heads h = heads::Heads::create(c, f.model.tokenizer().size(), f.model.embed_dim());
  GenerationOptions o;
  o.episodes = 3;
  o.horizon = 6;
  EXPECT_EQ(evaluate_generation(&f.model, &h, o).stopped, 3);
  o.stop_align = 0.999;  // the encoder almost never agrees this much
  const auto ev = evaluate_generation(&f.model, &h, o);
  EXPECT_LT(ev.stopped, 3);
  EXPECT_GT(ev.steps, 0);
  o.stop_align = 1.5;
  EXPECT_THROW(evaluate_generation(&f.model, &h, o), Error);

  EXPECT_EQ(heads::HeadsConfig::from_json({{"done", nlohmann::json::object()}}).done.align, 0.0);
  const heads::HeadsConfig on = heads::HeadsConfig::from_json({{"done", {{"align", 0.6}, {"rank", 8}}}});
  const heads::HeadsConfig back = heads::HeadsConfig::from_json(on.to_json());
  EXPECT_DOUBLE_EQ(back.done.align, 0.6);
  EXPECT_EQ(back.done.rank, 8);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"done", {{"align", 1.0}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"done", {{"rank", -1}}}}), Error);
}

// Per-episode traces agree with the totals, record the z followed (text mode: the command's mean
// text embedding), and the phrasing index finds a phrasing's own embedding nearest to itself.

}  // namespace
}  // namespace clasp::heads
