// A tiny untrained CLASP model on 10 generated episodes and tiny heads configurations, shared by
// the tests of models/heads and experiments/. Quality is not asserted on them (the model is
// random); losses must fall and every count must be consistent.
#pragma once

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

struct Fixture {
  sim::Dataset data;
  models::ClaspModel model;
};

inline models::ClaspConfig tiny_clasp_config() {
  models::ClaspConfig cc;
  cc.embed_dim = 8;
  cc.text = {16, 1, 2, 32, 0.0};
  cc.behaviour = {16, 1, 2, 32, 0.0};
  cc.head_hidden = 16;
  return cc;
}

inline Fixture make_fixture() {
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

inline models::Tokenizer grammar_tokenizer() {  // every word of every grammar phrasing
  std::vector<std::string> words;
  for (const auto& l : sim::all_labels())
    for (const auto& p : sim::all_phrasings(l)) words.push_back(p);
  return models::Tokenizer::build(words);
}

// make_fixture's episodes with a model whose tokenizer knows every grammar word (the fixture's
// knows only its 10 episodes' words).
inline Fixture make_grammar_fixture() {
  Fixture g = make_fixture();
  g.model = models::ClaspModel::create(tiny_clasp_config(), grammar_tokenizer(),
                                       g.data.episodes[0].feature_dim, 5);
  return g;
}

inline heads::HeadsConfig tiny_config() {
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


}  // namespace clasp::heads
