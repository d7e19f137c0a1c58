// A small seeded dataset generated in-process and a small CLASP configuration, shared by the
// model, episode-data and training tests.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "models/train/trainer.h"
#include "sim/generate.h"

namespace clasp::models::test_small {

inline const sim::Dataset& small_train() {
  static const sim::Dataset d = [] {
    sim::GenerateConfig g;
    g.split = sim::Split::kTrain;
    g.episodes = 128;
    g.seed = 515;
    g.threads = 2;
    return sim::generate_dataset(g, [] { return sim::make_true_state_features(); });
  }();
  return d;
}

inline ClaspConfig small_config(const std::string& variant, int epochs) {
  ClaspConfig c;
  c.variant = variant;
  c.embed_dim = 16;
  c.text = {16, 1, 2, 32, 0.0};
  c.behaviour = {16, 1, 2, 32, 0.0};
  c.head_hidden = 32;
  c.train.epochs = epochs;
  c.train.batch_size = 32;
  c.train.lr = 2e-3;
  c.train.warmup_steps = 5;
  c.train.threads = 2;
  c.train.seed = 9;
  c.train.checkpoint_every = 1;
  return c;
}

inline ClaspModel fresh(const ClaspConfig& c) {
  return ClaspModel::create(c, Tokenizer::build(all_phrasings(small_train())),
                            small_train().episodes[0].feature_dim, c.train.seed);
}

inline std::string temp_dir() {
  const auto d = std::filesystem::temp_directory_path() / "clasp_models_train_test";
  std::filesystem::create_directories(d);
  return d.string();
}

inline std::vector<float> flat_params(ClaspModel& m) {
  ParamList<float> ps;
  m.net().collect(ps);
  std::vector<float> out;
  for (auto* p : ps) out.insert(out.end(), p->value.data(), p->value.data() + p->value.size());
  return out;
}

}  // namespace clasp::models::test_small
