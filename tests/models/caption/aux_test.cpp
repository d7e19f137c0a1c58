// The auxiliary-heads pipeline on a tiny untrained CLASP model: prepare, train (few steps),
// save/load, caption and generation evaluation. Quality is not asserted here (the model is
// random); the losses must fall and every count must be consistent.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "models/caption/aux_eval.h"
#include "models/caption/aux_train.h"
#include "sim/generate.h"

namespace clasp::caption {
namespace {

struct Fixture {
  sim::Dataset data;
  models::ClaspModel model;
};

Fixture make_fixture() {
  sim::GenerateConfig gc;
  gc.episodes = 10;
  gc.seed = 3;
  gc.max_steps = 40;
  sim::Dataset data = sim::generate_dataset(gc, sim::make_true_state_features);
  models::ClaspConfig cc;
  cc.embed_dim = 8;
  cc.text = {16, 1, 2, 32, 0.0};
  cc.behaviour = {16, 1, 2, 32, 0.0};
  cc.head_hidden = 16;
  std::vector<std::string> texts;
  for (const auto& e : data.episodes) texts.insert(texts.end(), e.phrasings.begin(), e.phrasings.end());
  auto tok = models::Tokenizer::build(texts);
  auto model = models::ClaspModel::create(cc, tok, data.episodes[0].feature_dim, 5);
  return {std::move(data), std::move(model)};
}

AuxConfig tiny_config() {
  AuxConfig c;
  c.lm = {0, 16, 1, 2, 32, 40, 0.0};
  c.mapper.prefix_len = 4;
  c.mapper.layers = 1;
  c.mapper.heads = 2;
  c.mapper.ffn_dim = 32;
  c.prior.hidden = 16;
  c.policy.hidden = 16;
  c.train.lm_steps = 60;
  c.train.caption_steps = 60;
  c.train.prior_steps = 60;
  c.train.policy_steps = 60;
  c.train.batch_size = 8;
  c.train.lr = 3e-3;
  return c;
}

TEST(AuxHeads, TrainSaveLoadEvaluate) {
  const Fixture f = make_fixture();
  const auto eps = prepare_aux_episodes(f.model, f.data);
  ASSERT_EQ(eps.size(), f.data.episodes.size());
  std::vector<std::vector<int>> corpus;
  for (const auto& e : f.data.episodes)
    for (const auto& p : e.phrasings) corpus.push_back(f.model.tokenizer().encode(p, false, false));
  AuxTrainStats st;
  AuxHeads h = train_aux(tiny_config(), f.model, eps, corpus, &st, false);
  EXPECT_LT(st.lm_loss, st.lm_loss_first);
  EXPECT_LT(st.caption_loss, st.caption_loss_first);
  EXPECT_LT(st.prior_nll, st.prior_nll_first);
  EXPECT_LT(st.policy_loss, st.policy_loss_first);

  const std::string path = std::string(CLASP_BINARY_DIR) + "/aux_test.model";
  h.save(path);
  const AuxHeads back = AuxHeads::load(path);
  auto a = h.params();
  auto b = const_cast<AuxHeads&>(back).params();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i]->value, b[i]->value) << a[i]->name;

  const auto ce = evaluate_captions(f.model, back, f.data, 2, 12);
  EXPECT_EQ(ce.episodes, static_cast<int>(f.data.episodes.size()));
  EXPECT_LE(ce.correct, ce.well_formed);
  ASSERT_EQ(ce.examples.size(), f.data.episodes.size());
  EXPECT_EQ(ce.examples[0].truth, f.data.episodes[0].instruction);

  for (const char* mode : {"random", "text", "prior", "demonstrator"}) {
    GenerationOptions o;
    o.mode = parse_generation_mode(mode);
    o.episodes = 5;
    o.horizon = 15;
    const auto g = evaluate_generation(&f.model, &back, o);
    EXPECT_EQ(g.episodes, 5) << mode;
    EXPECT_LE(g.useful, 5);
    int fam = 0;
    for (int n : g.family_episodes) fam += n;
    EXPECT_EQ(fam, 5);
    // Same options, same numbers.
    const auto again = evaluate_generation(&f.model, &back, o);
    EXPECT_EQ(again.useful, g.useful) << mode;
    EXPECT_EQ(again.success, g.success) << mode;
  }
  GenerationOptions o;
  o.mode = GenerationMode::kText;
  EXPECT_THROW(evaluate_generation(nullptr, nullptr, o), Error);
  EXPECT_THROW(parse_generation_mode("dance"), Error);

  // A truncated file and a foreign file are refused with a clear error.
  {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream out(path + ".cut", std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  EXPECT_THROW(AuxHeads::load(path + ".cut"), Error);
  f.model.save(path + ".clasp");
  EXPECT_THROW(AuxHeads::load(path + ".clasp"), Error);
  std::remove((path + ".cut").c_str());
  std::remove((path + ".clasp").c_str());
  std::remove(path.c_str());
}

TEST(AuxHeads, ConfigRejectsUnknownKeysAndBadValues) {
  EXPECT_THROW(AuxConfig::from_json({{"lm", {{"dimm", 3}}}}), Error);
  EXPECT_THROW(AuxConfig::from_json({{"bogus", 1}}), Error);
  EXPECT_THROW(AuxConfig::from_json({{"train", {{"lr", -1.0}}}}), Error);
  EXPECT_THROW(AuxConfig::from_json({{"train", {{"batch_size", "x"}}}}), Error);
  EXPECT_EQ(AuxConfig::from_json(nullptr).mapper.prefix_len, 10);  // null: the defaults
  const AuxConfig c = AuxConfig::from_json({{"mapper", {{"prefix_len", 7}}}});
  EXPECT_EQ(c.mapper.prefix_len, 7);
  const AuxConfig round = AuxConfig::from_json(c.to_json());
  EXPECT_EQ(round.to_json(), c.to_json());
}

}  // namespace
}  // namespace clasp::caption
