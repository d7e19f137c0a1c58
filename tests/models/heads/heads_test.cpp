// The auxiliary-heads pipeline on a tiny untrained CLASP model: prepare, train (few steps),
// save/load, caption and generation evaluation. Quality is not asserted here (the model is
// random); the losses must fall and every count must be consistent.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <set>

#include "experiments/caption_eval.h"
#include "models/heads/generation.h"
#include "experiments/generation_eval.h"
#include "experiments/imitation_eval.h"
#include "models/heads/heads_training.h"
#include "models/heads/joint_training.h"
#include "models/policy/noisy_demos.h"
#include "models/policy/rollout.h"
#include "models/train/episode_data.h"
#include "sim/describes.h"
#include "sim/generate.h"
#include "sim/instructions.h"
#include "sim/split.h"

namespace clasp::heads {
using namespace clasp::experiments;
using namespace clasp::caption;  // the heads' nets and decoding
namespace {

struct Fixture {
  sim::Dataset data;
  models::ClaspModel model;
};

models::ClaspConfig tiny_clasp_config() {
  models::ClaspConfig cc;
  cc.embed_dim = 8;
  cc.text = {16, 1, 2, 32, 0.0};
  cc.behaviour = {16, 1, 2, 32, 0.0};
  cc.head_hidden = 16;
  return cc;
}

Fixture make_fixture() {
  sim::GenerateConfig gc;
  gc.episodes = 10;
  gc.seed = 3;
  gc.max_steps = 40;
  sim::Dataset data = sim::generate_dataset(gc, sim::make_true_state_features);
  std::vector<std::string> texts;
  for (const auto& e : data.episodes) texts.insert(texts.end(), e.phrasings.begin(), e.phrasings.end());
  auto tok = models::Tokenizer::build(texts);
  auto model = models::ClaspModel::create(tiny_clasp_config(), tok, data.episodes[0].feature_dim, 5);
  return {std::move(data), std::move(model)};
}

models::Tokenizer grammar_tokenizer() {  // every word of every grammar phrasing
  std::vector<std::string> words;
  for (const auto& l : sim::all_labels())
    for (const auto& p : sim::all_phrasings(l)) words.push_back(p);
  return models::Tokenizer::build(words);
}

// make_fixture's episodes with a model whose tokenizer knows every grammar word (the fixture's
// knows only its 10 episodes' words).
Fixture make_grammar_fixture() {
  Fixture g = make_fixture();
  g.model = models::ClaspModel::create(tiny_clasp_config(), grammar_tokenizer(),
                                       g.data.episodes[0].feature_dim, 5);
  return g;
}

heads::HeadsConfig tiny_config() {
  heads::HeadsConfig c;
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

TEST(Heads, TrainSaveLoadEvaluate) {
  const Fixture f = make_fixture();
  const auto eps = heads::encode_episodes(f.model, f.data);
  ASSERT_EQ(eps.size(), f.data.episodes.size());
  std::vector<std::vector<int>> corpus;
  for (const auto& e : f.data.episodes)
    for (const auto& p : e.phrasings) corpus.push_back(f.model.tokenizer().encode(p, false, false));
  heads::TrainStats st;
  heads::Heads h = heads::train_heads(tiny_config(), f.model, eps, corpus, &st, false);
  EXPECT_LT(st.lm_loss, st.lm_loss_first);
  EXPECT_LT(st.caption_loss, st.caption_loss_first);
  EXPECT_LT(st.prior_nll, st.prior_nll_first);
  EXPECT_LT(st.policy_loss, st.policy_loss_first);

  const std::string path = std::string(CLASP_BINARY_DIR) + "/aux_test.model";
  h.save(path);
  const heads::Heads back = heads::Heads::load(path);
  auto a = h.params();
  auto b = const_cast<heads::Heads&>(back).params();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i]->value, b[i]->value) << a[i]->name;

  const auto ce = evaluate_captions(f.model, back, f.data, 2, 12);
  EXPECT_EQ(ce.episodes, static_cast<int>(f.data.episodes.size()));
  EXPECT_LE(ce.correct, ce.well_formed);
  ASSERT_EQ(ce.examples.size(), f.data.episodes.size());
  EXPECT_EQ(ce.examples[0].truth, f.data.episodes[0].instruction);
  // in_beam: the whole beam is looked at, so a right caption is always in it.
  int in_beam = 0;
  for (const auto& ex : ce.examples) {
    if (ex.correct) EXPECT_TRUE(ex.in_beam) << ex.caption;
    in_beam += ex.in_beam;
  }
  EXPECT_EQ(ce.in_beam, in_beam);
  EXPECT_DOUBLE_EQ(ce.to_json()["in_beam"].get<double>(), ce.share(in_beam));
  // Retrieved phrasings join the beam only under re-ranking (they need the aligned space's judge).
  CaptionOptions with_retrieved;
  with_retrieved.beam = 2;
  with_retrieved.max_length = 12;
  with_retrieved.retrieved = 4;
  EXPECT_THROW(evaluate_captions(f.model, back, f.data, with_retrieved), Error);
  with_retrieved.rerank_lm_weight = 0.5;
  const auto cr = evaluate_captions(f.model, back, f.data, with_retrieved);
  EXPECT_EQ(cr.episodes, ce.episodes);
  with_retrieved.project_temperature = 0.1;
  EXPECT_THROW(evaluate_captions(f.model, back, f.data, with_retrieved), Error);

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
  EXPECT_THROW(heads::Heads::load(path + ".cut"), Error);
  f.model.save(path + ".clasp");
  EXPECT_THROW(heads::Heads::load(path + ".clasp"), Error);
  std::remove((path + ".cut").c_str());
  std::remove((path + ".clasp").c_str());
  std::remove(path.c_str());
}

TEST(Heads, ConfigRejectsUnknownKeysAndBadValues) {
  EXPECT_THROW(heads::HeadsConfig::from_json({{"lm", {{"dimm", 3}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"bogus", 1}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"lr", -1.0}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"batch_size", "x"}}}}), Error);
  EXPECT_EQ(heads::HeadsConfig::from_json(nullptr).mapper.prefix_len, 10);  // null: the defaults
  const heads::HeadsConfig c = heads::HeadsConfig::from_json({{"mapper", {{"prefix_len", 7}}}});
  EXPECT_EQ(c.mapper.prefix_len, 7);
  const heads::HeadsConfig round = heads::HeadsConfig::from_json(c.to_json());
  EXPECT_EQ(round.to_json(), c.to_json());
}

TEST(Heads, ConfigPolicyAndCorpusOptions) {
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"policy_batch", 0}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"policy_lr", -1e-3}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"dart_episodes", -1}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"dart_noise", -0.5}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"lm_corpus", "web"}}}}), Error);
  const heads::HeadsConfig c = heads::HeadsConfig::from_json(
      {{"train", {{"policy_batch", 512}, {"policy_lr", 2e-3}, {"dart_episodes", 7},
                  {"dart_noise", 0.4}, {"dart_seed", 9}, {"lm_corpus", "grammar"}}}});
  EXPECT_EQ(c.train.policy_batch, 512);
  EXPECT_EQ(c.train.dart_episodes, 7);
  EXPECT_EQ(c.train.lm_corpus, "grammar");
  EXPECT_EQ(heads::HeadsConfig::from_json(c.to_json()).to_json(), c.to_json());
  // Files written before these keys existed load with the old behaviour.
  const heads::HeadsConfig old = heads::HeadsConfig::from_json({{"train", {{"lm_steps", 5}}}});
  EXPECT_EQ(old.train.lm_corpus, "train");
  EXPECT_EQ(old.train.dart_episodes, 0);
  EXPECT_EQ(old.train.policy_batch, 128);
  // z noise for the policy, the prior's fitting target and its standardisation.
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"policy_z_noise", -0.1}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"prior_sample_z", 3}}}}), Error);
  EXPECT_EQ(old.train.policy_z_noise, 0.0);
  EXPECT_TRUE(old.train.prior_sample_z);
  EXPECT_FALSE(old.prior.standardise);
  const heads::HeadsConfig s5 = heads::HeadsConfig::from_json(
      {{"prior", {{"standardise", true}}},
       {"train", {{"policy_z_noise", 0.07}, {"prior_sample_z", false}}}});
  const heads::HeadsConfig s5back = heads::HeadsConfig::from_json(s5.to_json());
  EXPECT_TRUE(s5back.prior.standardise);
  EXPECT_FALSE(s5back.train.prior_sample_z);
  EXPECT_DOUBLE_EQ(s5back.train.policy_z_noise, 0.07);
  EXPECT_EQ(old.train.caption_text_share, 0.0);
  EXPECT_EQ(old.train.caption_text_corpus, "train");
  EXPECT_EQ(old.train.caption_noise, 0.0);
}

TEST(Heads, ConfigCaptionTextOptions) {
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"caption_text_share", 1.5}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"caption_text_share", -0.1}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"caption_noise", -0.1}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"caption_text_corpus", "web"}}}}), Error);
  const heads::HeadsConfig c = heads::HeadsConfig::from_json(
      {{"train", {{"caption_text_share", 0.5}, {"caption_text_corpus", "grammar"},
                  {"caption_noise", 0.05}}}});
  EXPECT_EQ(c.train.caption_text_share, 0.5);
  EXPECT_EQ(c.train.caption_text_corpus, "grammar");
  EXPECT_EQ(c.train.caption_noise, 0.05);
  EXPECT_FALSE(c.train.caption_text_shift);  // off unless asked for
  EXPECT_EQ(heads::HeadsConfig::from_json(c.to_json()).to_json(), c.to_json());
  EXPECT_TRUE(heads::HeadsConfig::from_json({{"train", {{"caption_text_shift", true}}}}).train.caption_text_shift);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"caption_text_shift", 2.5}}}}), Error);
}

// The "caption" section: how the captioner orders its n-best. Absent (every older
// file) = the beam's order, and such heads write no section; on round-trips; bad keys -> Error.
TEST(Heads, ConfigCaptionRerankSection) {
  const heads::HeadsConfig old_style = heads::HeadsConfig::from_json(nlohmann::json::object());
  EXPECT_FALSE(old_style.caption.enabled);
  EXPECT_FALSE(old_style.to_json().contains("caption"));
  const heads::HeadsConfig c =
      heads::HeadsConfig::from_json({{"caption", {{"rerank", true}, {"rerank_lm_weight", 0.25}}}});
  EXPECT_TRUE(c.caption.enabled);
  EXPECT_EQ(c.caption.lm_weight, 0.25);
  const heads::HeadsConfig back = heads::HeadsConfig::from_json(c.to_json());
  EXPECT_TRUE(back.caption.enabled);
  EXPECT_EQ(back.caption.lm_weight, 0.25);
  EXPECT_FALSE(heads::HeadsConfig::from_json({{"caption", {{"rerank", false}}}}).to_json().contains("caption"));
  EXPECT_THROW(heads::HeadsConfig::from_json({{"caption", {{"rerank", true}, {"beam", 5}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"caption", {{"rerank", "yes"}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"caption", {{"rerank_lm_weight", -1.0}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"caption", 1}}), Error);
  // well_formed_first: written only when on, round-trips, needs re-ranking.
  EXPECT_FALSE(back.caption.well_formed_first);
  EXPECT_FALSE(back.to_json()["caption"].contains("well_formed_first"));
  const heads::HeadsConfig w = heads::HeadsConfig::from_json({{"caption", {{"rerank", true}, {"well_formed_first", true}}}});
  EXPECT_TRUE(heads::HeadsConfig::from_json(w.to_json()).caption.well_formed_first);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"caption", {{"well_formed_first", true}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"caption", {{"rerank", true}, {"well_formed_first", 1}}}}), Error);
}

// The mapper on text embeddings too (caption_text_share): with the episodes' own instructions and
// with the grammar's sentences the caption loss falls; the grammar pairs are every grammar
// sentence with its text embedding; the paper's setting (share 0) ignores any text pairs given.
TEST(Heads, CaptionHeadTrainsOnTextEmbeddings) {
  const Fixture f = make_fixture();
  const auto eps = heads::encode_episodes(f.model, f.data);
  heads::HeadsConfig c = tiny_config();
  EXPECT_TRUE(prepare_caption_texts(f.model, c.train).empty());  // share 0
  c.train.caption_text_share = 0.5;
  EXPECT_TRUE(prepare_caption_texts(f.model, c.train).empty());  // "train": the episodes' own
  c.train.caption_text_corpus = "grammar";
  c.train.caption_noise = 0.05;
  const Fixture g = make_grammar_fixture();
  const auto texts = prepare_caption_texts(g.model, c.train);
  EXPECT_EQ(texts.size(), grammar_sentences().size());
  ASSERT_FALSE(texts.empty());
  EXPECT_EQ(texts[0].z_l_mu.cols(), 8);
  EXPECT_EQ(g.model.tokenizer().decode(texts[0].caption), sim::normalise_text(grammar_sentences()[0]));
  for (const auto& x : texts) {
    ASSERT_TRUE(x.label.has_value());
    EXPECT_EQ(sim::parse_instruction(g.model.tokenizer().decode(x.caption)), x.label);
  }
  const auto geps = heads::encode_episodes(g.model, g.data);
  for (const bool grammar : {false, true}) {
    c.train.caption_text_corpus = grammar ? "grammar" : "train";
    heads::Heads h = heads::Heads::create(c, g.model.tokenizer().size(), 8);
    std::vector<std::vector<int>> corpus;
    for (const auto& e : geps) corpus.push_back(e.caption);
    pretrain_lm(h, corpus, nullptr, false);
    heads::TrainStats st;
    train_caption_head(h, true, geps, &st, false, grammar ? texts : std::vector<heads::EncodedEpisode>{});
    EXPECT_LT(st.caption_loss, st.caption_loss_first) << grammar;
  }
  // Text rows moved across the modality gap (caption_text_shift) train too, and differently.
  {
    c.train.caption_text_corpus = "grammar";
    heads::Heads plain = heads::Heads::create(c, g.model.tokenizer().size(), 8);
    c.train.caption_text_shift = true;
    heads::Heads shifted = heads::Heads::create(c, g.model.tokenizer().size(), 8);
    c.train.caption_text_shift = false;
    heads::TrainStats st;
    train_caption_head(plain, true, geps, nullptr, false, texts);
    train_caption_head(shifted, true, geps, &st, false, texts);
    EXPECT_LT(st.caption_loss, st.caption_loss_first);
    models::ParamList<float> lp, ls;
    plain.mapper.collect(lp);
    shifted.mapper.collect(ls);
    bool moved = false;
    for (size_t i = 0; i < lp.size(); ++i) moved = moved || lp[i]->value != ls[i]->value;
    EXPECT_TRUE(moved);
  }
  // Share 0: text pairs are ignored (the paper's batches, bit for bit).
  heads::HeadsConfig paper = tiny_config();
  heads::Heads a = heads::Heads::create(paper, g.model.tokenizer().size(), 8);
  heads::Heads b = heads::Heads::create(paper, g.model.tokenizer().size(), 8);
  train_caption_head(a, true, geps, nullptr, false);
  train_caption_head(b, true, geps, nullptr, false, texts);
  auto pa = a.mapper, pb = b.mapper;
  models::ParamList<float> la, lb;
  pa.collect(la);
  pb.collect(lb);
  for (size_t i = 0; i < la.size(); ++i) EXPECT_EQ(la[i]->value, lb[i]->value) << la[i]->name;
  // Text rows need text embeddings; the "grammar" corpus needs its sentences.
  std::vector<heads::EncodedEpisode> bad(1);
  bad[0].caption = {1};
  heads::Heads h = heads::Heads::create(c, g.model.tokenizer().size(), 8);
  EXPECT_THROW(train_caption_head(h, true, geps, nullptr, false, bad), Error);
  EXPECT_THROW(train_caption_head(h, true, geps, nullptr, false), Error);
}

// caption_target "canonical": every label has one canonical phrasing, a phrasing of that label
// with no held-out word; every phrasing of a command maps to it (and "instruction" maps nothing);
// a row without a label is refused; the grammar's text rows carry their labels. The mapper learning it reaches a lower caption loss
// than learning the episodes' own wordings (one sentence per command instead of many), and the
// key round-trips the config, written only when not the paper's.
TEST(Heads, CanonicalCaptionTargetSaysOnePhrasingPerCommand) {
  std::set<std::string> canonical;
  for (const auto& label : sim::all_labels()) {
    const std::string c = canonical_phrasing(label);
    EXPECT_FALSE(sim::phrasing_held_out(c)) << c;
    const auto back = sim::parse_instruction(c);
    ASSERT_TRUE(back.has_value()) << c;
    EXPECT_EQ(*back, label) << c;
    canonical.insert(c);
  }
  EXPECT_EQ(canonical.size(), sim::all_labels().size());

  const Fixture g = make_grammar_fixture();
  const auto& tok = g.model.tokenizer();
  heads::HeadsConfig c = tiny_config();
  EXPECT_FALSE(caption_target_fn(c.train, tok));
  c.train.caption_target = "canonical";
  const auto target = caption_target_fn(c.train, tok);
  ASSERT_TRUE(target);
  const auto label = sim::all_labels()[7];
  const auto want = tok.encode(canonical_phrasing(label), false, false);
  for (const auto& p : sim::all_phrasings(label))
    EXPECT_EQ(target(tok.encode(p, false, false), label), want) << p;
  EXPECT_THROW(target(want, std::nullopt), Error);

  // Each episode's caption is a random one of its phrasings, so wordings vary within a command.
  auto geps = heads::encode_episodes(g.model, g.data);
  Rng rng(4);
  for (size_t i = 0; i < geps.size(); ++i) {
    const auto& ph = g.data.episodes[i].phrasings;
    std::string p;
    do p = ph[rng.below(ph.size())]; while (sim::phrasing_held_out(p));
    geps[i].caption = tok.encode(p, false, false);
  }
  const auto corpus = lm_corpus("grammar", tok, g.data);
  double loss[2];
  for (const bool canon : {false, true}) {
    heads::HeadsConfig k = tiny_config();
    k.train.caption_steps = 200;
    heads::Heads h = heads::Heads::create(k, tok.size(), 8);
    pretrain_lm(h, corpus, nullptr, false);
    heads::TrainStats st;
    train_caption_head(h, true, geps, &st, false, {}, canon ? target : CaptionTargetFn{});
    loss[canon] = st.caption_loss;
  }
  EXPECT_LT(loss[1], loss[0]);

  EXPECT_FALSE(tiny_config().to_json()["train"].contains("caption_target"));
  EXPECT_EQ(heads::HeadsConfig::from_json(c.to_json()).train.caption_target, "canonical");
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"caption_target", "shortest"}}}}), Error);
}

// "train" holds the data's phrasings only; "grammar" every label's phrasings, held-out label
// combinations included, and never a held-out word.
TEST(Heads, LmCorpusGrammarAddsHeldOutLabelsNotHeldOutWords) {
  const Fixture f = make_fixture();
  std::vector<std::string> words;
  for (const auto& l : sim::all_labels())
    for (const auto& p : sim::all_phrasings(l)) words.push_back(p);
  const auto tok = models::Tokenizer::build(words);  // knows every word, held-out ones too
  const auto train = lm_corpus("train", tok, f.data);
  const auto grammar = lm_corpus("grammar", tok, f.data);
  size_t phrasings = 0;
  for (const auto& e : f.data.episodes) phrasings += e.phrasings.size();
  EXPECT_EQ(train.size(), phrasings);
  EXPECT_GT(grammar.size(), 10 * train.size());
  std::set<std::vector<int>> in_grammar(grammar.begin(), grammar.end());
  for (const auto& s : train) EXPECT_TRUE(in_grammar.count(s)) << tok.decode(s);
  int held_out_labels = 0;
  for (const auto& s : grammar) {
    const std::string text = tok.decode(s);
    ASSERT_FALSE(sim::phrasing_held_out(text)) << text;
    const auto label = sim::parse_instruction(text);
    ASSERT_TRUE(label.has_value()) << text;
    held_out_labels += sim::label_held_out(*label);
  }
  EXPECT_GT(held_out_labels, 0);
  EXPECT_THROW(lm_corpus("web", tok, f.data), Error);
}

// The policy alone on clean demonstrations, then with noise-injected ones. Held out: the same
// commands on states the clean demonstrations never visit (the demonstrator on a board perturbed
// with other noise; the tiny model's untrained text encoder gives unrelated commands unrelated z,
// so fresh commands could not be imitated by any policy). The imitation error there must fall
// well below the zero action's, and further with noise-injected training (DART's point).
TEST(Heads, PolicyImitatesOffPathStates) {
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
TEST(Heads, DoneHeadClassifiesHeldOutStatesAndStopsAtTheGoal) {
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
TEST(Heads, RetrievedCaptionsAreGrammarPhrasings) {
  const Fixture f = make_fixture();
  const CaptionEval a = retrieve_captions(f.model, f.data), b = retrieve_captions(f.model, f.data);
  EXPECT_EQ(a.episodes, static_cast<int>(f.data.episodes.size()));
  EXPECT_GE(a.well_formed_share(), 0.9);
  int describes = 0;
  double uniform = 0;
  for (size_t i = 0; i < a.examples.size(); ++i) {
    const auto& ex = a.examples[i];
    const auto& e = f.data.episodes[i];
    EXPECT_EQ(ex.caption, b.examples[i].caption);
    // "Describes" is the oracle's verdict on the caption's own label for this episode; an exact
    // label on a successful demonstration always describes it.
    const auto label = sim::parse_instruction(ex.caption);
    EXPECT_EQ(ex.describes, label && sim::label_describes(*label, e)) << ex.caption;
    if (ex.correct && e.success) {
      EXPECT_TRUE(ex.describes) << ex.caption;
    }
    if (e.success) {
      EXPECT_GT(ex.chance_describes(), 0.0);  // its own label at least
    }
    EXPECT_LT(ex.chance_describes(), 0.05);
    EXPECT_EQ(ex.describing_labels, static_cast<int>(sim::describing_labels(e).size()));
    EXPECT_EQ(ex.truth_label, e.label.key());
    EXPECT_EQ(ex.caption_label, label ? label->key() : "");
    uniform += ex.describing_labels ? 1.0 / ex.describing_labels : 0.0;
    describes += ex.describes;
  }
  EXPECT_EQ(a.describes, describes);
  // A mean of 1 / k over episodes with k >= 1 describing labels (the fixture has successes).
  EXPECT_NEAR(a.uniform_describer_exact(), uniform / a.episodes, 1e-12);
  EXPECT_GT(a.uniform_describer_exact(), 0.0);
  EXPECT_LE(a.uniform_describer_exact(), 1.0);
  int held_out = 0;
  for (const auto& e : f.data.episodes) held_out += sim::label_held_out(e.label);
  const auto groups = a.by_subgroup();
  int grouped = 0;
  for (const auto& [name, g] : groups.items()) grouped += g["episodes"].get<int>();
  EXPECT_EQ(grouped, a.episodes);
  if (held_out == 0) {
    EXPECT_FALSE(groups.contains("held_out_label"));
  } else {
    EXPECT_EQ(groups["held_out_label"]["episodes"].get<int>(), held_out);
  }
  EXPECT_EQ(a.to_json()["describes"].get<double>(), a.share(describes));
  EXPECT_THROW(retrieve_captions(f.model, sim::Dataset{}), Error);
}

// The per-half figures count each example once, in its own half.
TEST(Heads, CaptionEvalSplitsByHeldOutLabel) {
  CaptionEval ev;
  CaptionExample right_held_out, wrong_held_out, described_seen;
  right_held_out.held_out_label = wrong_held_out.held_out_label = true;
  right_held_out.correct = right_held_out.describes = true;
  described_seen.describes = true;
  for (const auto& e : {right_held_out, wrong_held_out, described_seen}) ev.add(e);
  const auto g = ev.to_json()["by_subgroup"];
  EXPECT_EQ(g["held_out_label"]["episodes"], 2);
  EXPECT_DOUBLE_EQ(g["held_out_label"]["accuracy"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(g["held_out_label"]["describes"].get<double>(), 0.5);
  EXPECT_EQ(g["seen_label"]["episodes"], 1);
  EXPECT_DOUBLE_EQ(g["seen_label"]["accuracy"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(g["seen_label"]["describes"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(ev.share(ev.describes), 2.0 / 3.0);
}

// Heads without a done head (every file before it) load, run to the horizon under --stop auto
// and refuse --stop done; bad done settings are refused; joint training refuses the head.
TEST(Heads, DoneHeadIsOptional) {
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
TEST(Heads, PriorDrawsRedrawUnderTheirChecks) {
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
TEST(Heads, PriorRolloutHasItsOwnBudgetAndStop) {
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
TEST(Heads, DoneHeadRelationFeaturesRoundTrip) {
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
TEST(Heads, StopAlignmentAsksTheBehaviourEncoder) {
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
TEST(Heads, GenerationTracesMatchTheTotals) {
  const Fixture f = make_fixture();
  heads::HeadsConfig c = tiny_config();
  c.done.enabled = true;
  const heads::Heads h = heads::Heads::create(c, f.model.tokenizer().size(), f.model.embed_dim());
  for (auto mode : {GenerationMode::kText, GenerationMode::kPrior, GenerationMode::kRandom}) {
    std::vector<GenerationTrace> traces;
    GenerationOptions o;
    o.mode = mode;
    o.episodes = 5;
    o.horizon = 12;
    o.traces = &traces;
    const auto ev = evaluate_generation(&f.model, &h, o);
    ASSERT_EQ(traces.size(), 5u);
    int useful = 0, still = 0;
    long steps = 0;
    for (const auto& t : traces) {
      useful += t.useful;
      still += !t.moved;
      steps += t.steps;
      EXPECT_EQ(t.z.empty(), mode == GenerationMode::kRandom);
      if (mode != GenerationMode::kRandom) {
        EXPECT_GE(t.done_p0, 0.0);
        EXPECT_LE(t.done_p0, 1.0);
        EXPECT_GE(t.done_max, t.done_p0 - 1e-6);  // the largest p(done) on the path, s_0 included
        EXPECT_GE(t.reach, 0.0);
      }
      // The path's events: a useful end was useful from some step on; an end with a block off the
      // board had it go off at some step; a behaviour without either has neither recorded.
      if (t.useful) EXPECT_GE(t.useful_step, 0);
      if (t.pushed_off) EXPECT_GE(t.off_step, 0);
      EXPECT_LE(t.useful_step, t.steps);
      EXPECT_LE(t.off_step, t.steps);
    }
    EXPECT_EQ(useful, ev.useful);
    EXPECT_EQ(still, ev.still);
    EXPECT_EQ(steps, ev.steps);
    if (mode == GenerationMode::kText) {
      const auto g = f.model.encode_text(traces[0].instruction);
      for (size_t d = 0; d < g.mean.size(); ++d) EXPECT_FLOAT_EQ(traces[0].z[d], g.mean[d]);
    }
  }
  const PhrasingIndex ix = PhrasingIndex::build(f.model);
  ASSERT_EQ(ix.sentences.size(), ix.labels.size());
  ASSERT_GT(ix.means.rows(), 100);
  const auto [best, cosine] = ix.nearest(ix.means.row(42));
  EXPECT_NEAR(cosine, 1.0, 1e-5);
  EXPECT_NEAR(ix.means.row(best).dot(ix.means.row(42)), 1.0, 1e-5);
  EXPECT_THROW(ix.nearest(models::MatF::Ones(1, 3)), Error);
}

}  // namespace
}  // namespace clasp::heads
