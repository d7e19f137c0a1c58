#include "models/clasp_model.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "models/core/checkpoint.h"
#include "sim/board.h"
#include "sim/state.h"

namespace clasp::models {

namespace {
constexpr int kMaxFeatureDim = 4096;

GaussianEmbedding row_embedding(const GaussianOut<float>& g, Eigen::Index i) {
  GaussianEmbedding e;
  e.mean.assign(g.mu.row(i).data(), g.mu.row(i).data() + g.mu.cols());
  e.sigma.assign(g.sigma.row(i).data(), g.sigma.row(i).data() + g.sigma.cols());
  return e;
}

// Every value is checked, also those of steps a stride leaves out.
void check_trajectory(std::span<const float> features, std::span<const float> actions, int T,
                      int fd, int max_steps) {
  CLASP_CHECK(T >= 1, "behaviour: needs at least one step, got T = ", T);
  CLASP_CHECK(T <= max_steps, "behaviour: ", T, " steps exceed the model's maximum ", max_steps);
  CLASP_CHECK(actions.size() == static_cast<size_t>(T) * 2, "behaviour: actions hold ",
              actions.size(), " values, expected T x 2 = ", 2 * T);
  const size_t n = features.size();
  CLASP_CHECK(n == static_cast<size_t>(T) * fd || n == static_cast<size_t>(T + 1) * fd,
              "behaviour: features hold ", n, " values, expected T x ", fd, " or (T+1) x ", fd,
              " for T = ", T);
  for (size_t i = 0; i < n; ++i)
    CLASP_CHECK(std::isfinite(features[i]), "behaviour: non-finite feature at step ", i / fd,
                ", column ", i % fd);
  for (size_t i = 0; i < actions.size(); ++i)
    CLASP_CHECK(std::isfinite(actions[i]), "behaviour: non-finite action at step ", i / 2);
}

// A validated trajectory: `rows` states of `fd` features (T or T + 1) and T actions (x, y).
struct Trajectory {
  std::span<const float> features, actions;
  int fd, T, rows;
  float feature(int t, int k) const { return features[static_cast<size_t>(t) * fd + k]; }
};

// The step rows (after `blocks` block tokens): each kept state's step columns, their change
// since the first state, the blocks relative to the effector, and the actions the row stands for.
void fill_step_rows(const ClaspConfig& config, const Trajectory& tr, const std::vector<int>& kept,
                    int blocks, MatF& x) {
  const bool deltas = config.behaviour_deltas, relative = config.behaviour_effector_relative;
  // The step columns read from each state: all of them, or only the effector's (x, y).
  const int sf = config.behaviour_step_feature_width(tr.fd);
  const int f0 = tr.fd - sf;
  const int relative_col = deltas ? 2 * sf : sf;
  const int action_col = relative_col + (relative ? 2 * sim::kNumBlocks : 0);
  const float inv = static_cast<float>(1.0 / sim::kOracleMaxStep);
  for (size_t i = 0; i < kept.size(); ++i) {
    const int t = kept[i], r = blocks + static_cast<int>(i);
    for (int k = 0; k < sf; ++k) {
      x(r, k) = tr.feature(t, f0 + k);
      if (deltas) x(r, sf + k) = x(r, k) - tr.feature(0, f0 + k);
    }
    if (relative) {
      // sim::state_vector: block i at [5i, 5i+5) = x, y, cos, sin, visible; effector x, y last.
      const int ex = sim::kNumBlocks * sim::kPerBlockDim;
      for (int b = 0; b < sim::kNumBlocks; ++b) {
        const int o = b * sim::kPerBlockDim;
        const float visible = tr.feature(t, o + 4);
        x(r, relative_col + 2 * b) = visible * (tr.feature(t, o) - tr.feature(t, ex));
        x(r, relative_col + 2 * b + 1) = visible * (tr.feature(t, o + 1) - tr.feature(t, ex + 1));
      }
    }
    // The actions this row stands for: steps [t, next kept step), summed.
    const int until = std::min(i + 1 < kept.size() ? kept[i + 1] : tr.rows, tr.T);
    for (int s = t; s < until; ++s)
      for (int k = 0; k < 2; ++k) x(r, action_col + k) += tr.actions[static_cast<size_t>(s) * 2 + k] * inv;
  }
}

// Rows 0..kNumBlocks-1 from column c0: each block's start and end state, its displacement and
// its identity.
void fill_block_tokens(const Trajectory& tr, int c0, MatF& x) {
  static_assert(ClaspConfig::kBlockTokenWidth == 2 * sim::kPerBlockDim + 2 + sim::kNumBlocks + 1,
                "block-token columns follow the state-vector layout");
  const int last = tr.rows - 1;
  for (int b = 0; b < sim::kNumBlocks; ++b) {
    const int o = b * sim::kPerBlockDim;
    for (int k = 0; k < sim::kPerBlockDim; ++k) {
      x(b, c0 + k) = tr.feature(0, o + k);
      x(b, c0 + sim::kPerBlockDim + k) = tr.feature(last, o + k);
    }
    x(b, c0 + 10) = tr.feature(last, o) - tr.feature(0, o);
    x(b, c0 + 11) = tr.feature(last, o + 1) - tr.feature(0, o + 1);
    x(b, c0 + 12 + b) = 1.0f;
    x(b, c0 + 12 + sim::kNumBlocks) = 1.0f;
  }
}

// The block tokens' relation columns from r0: each block's offset to every other block at the
// start and at the end.
void fill_block_relations(const Trajectory& tr, int r0, MatF& x) {
  static_assert(ClaspConfig::kBlockRelationWidth == 4 * sim::kNumBlocks,
                "per other block: start and end offsets (x, y)");
  const int last = tr.rows - 1;
  for (int b = 0; b < sim::kNumBlocks; ++b)
    for (int j = 0; j < sim::kNumBlocks; ++j) {
      if (j == b) continue;
      const int ob = b * sim::kPerBlockDim, oj = j * sim::kPerBlockDim;
      for (int phase = 0; phase < 2; ++phase) {
        const int t = phase == 0 ? 0 : last;
        // Visibility is 0 or 1: an offset to or from a block off the board carries nothing.
        const float both = tr.feature(t, ob + 4) * tr.feature(t, oj + 4);
        for (int k = 0; k < 2; ++k)
          x(b, r0 + 4 * j + 2 * phase + k) = both * (tr.feature(t, ob + k) - tr.feature(t, oj + k));
      }
    }
}
}  // namespace

ClaspModel ClaspModel::create(const ClaspConfig& config, Tokenizer tokenizer, int feature_dim,
                              uint64_t seed) {
  CLASP_CHECK(feature_dim > 0 && feature_dim <= kMaxFeatureDim, "bad feature_dim ", feature_dim);
  CLASP_CHECK(!config.behaviour_effector_relative || feature_dim == sim::kStateDim,
              "behaviour.effector_relative needs the state-vector layout (feature_dim ",
              sim::kStateDim, "), got feature_dim ", feature_dim);
  CLASP_CHECK(!config.behaviour_block_tokens || feature_dim == sim::kStateDim,
              "behaviour.block_tokens needs the state-vector layout (feature_dim ",
              sim::kStateDim, "), got feature_dim ", feature_dim);
  CLASP_CHECK(config.behaviour_step_features == "all" || feature_dim == sim::kStateDim,
              "behaviour.step_features 'effector' needs the state-vector layout (feature_dim ",
              sim::kStateDim, "), got feature_dim ", feature_dim);
  ClaspModel m;
  m.config_ = config;
  m.tokenizer_ = std::move(tokenizer);
  m.feature_dim_ = feature_dim;
  Rng rng(seed);
  m.net_ = ClaspNetT<float>(config.net_config(m.tokenizer_.size(), feature_dim), rng);
  m.train_state_ = std::make_shared<nlohmann::json>(nlohmann::json::object());
  return m;
}

void ClaspModel::save(const std::string& path, const nlohmann::json* train_state) const {
  nlohmann::json meta = {{"format", "clasp-model"},
                         {"config", config_.to_json()},
                         {"tokenizer", tokenizer_.to_json()},
                         {"feature_dim", feature_dim_},
                         {"train_state", train_state ? *train_state : nlohmann::json::object()}};
  Checkpoint c;
  c.meta_json = meta.dump();
  ParamList<float> params;
  const_cast<ClaspNetT<float>&>(net_).collect(params);  // collect only lists pointers
  c.add_params(params, train_state != nullptr);
  c.save(path);
}

ClaspModel ClaspModel::load(const std::string& path) {
  const Checkpoint c = Checkpoint::load(path);
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(c.meta_json);
  } catch (const nlohmann::json::exception& e) {
    CLASP_CHECK_CODE(false, ErrorCode::kCorrupt, path, ": model metadata is not JSON: ", e.what());
  }
  CLASP_CHECK_CODE(meta.is_object() && meta.value("format", "") == "clasp-model",
                   ErrorCode::kCorrupt, path, ": not a CLASP model file");
  ClaspModel m;
  try {
    m = create(ClaspConfig::from_json(meta.at("config")),
               Tokenizer::from_json(meta.at("tokenizer")), meta.at("feature_dim").get<int>(), 0);
  } catch (const nlohmann::json::exception& e) {
    CLASP_CHECK_CODE(false, ErrorCode::kCorrupt, path, ": bad model metadata: ", e.what());
  }
  ParamList<float> params;
  m.net_.collect(params);
  c.load_params(params, false);
  *m.train_state_ = meta.value("train_state", nlohmann::json::object());
  return m;
}

void ClaspModel::restore_moments(const std::string& path) {
  const Checkpoint c = Checkpoint::load(path);
  ParamList<float> params;
  net_.collect(params);
  c.load_params(params, true);
}

const nlohmann::json& ClaspModel::train_state() const { return *train_state_; }

std::vector<int> ClaspModel::tokens(std::string_view text) const {
  return tokenizer_.encode(text, true, true, config_.max_tokens);
}

MatF ClaspModel::step_rows(std::span<const float> features, std::span<const float> actions,
                           int T) const {
  const int fd = feature_dim_;
  check_trajectory(features, actions, T, fd, config_.max_steps);
  const int rows = static_cast<int>(features.size() / fd);
  // Kept steps: 0, stride, 2 * stride, ... and always the last row (the final state).
  const int stride = config_.behaviour_stride;
  std::vector<int> kept;
  for (int t = 0; t < rows; t += stride) kept.push_back(t);
  if (kept.back() != rows - 1) kept.push_back(rows - 1);
  const int blocks = config_.behaviour_block_tokens ? sim::kNumBlocks : 0;
  MatF x = MatF::Zero(blocks + static_cast<int>(kept.size()), config_.behaviour_row_width(fd));
  const Trajectory tr{features, actions, fd, T, rows};
  fill_step_rows(config_, tr, kept, blocks, x);
  if (blocks > 0) {
    const int c0 = config_.behaviour_step_width(fd);
    fill_block_tokens(tr, c0, x);
    if (config_.behaviour_block_relations) fill_block_relations(tr, c0 + ClaspConfig::kBlockTokenWidth, x);
  }
  return x;
}

void ClaspModel::pack_steps(const std::vector<const MatF*>& steps, MatF& packed,
                            SeqLayout& layout) {
  std::vector<int> lengths;
  for (const auto* s : steps) lengths.push_back(static_cast<int>(s->rows()));
  layout = SeqLayout::from_lengths(lengths);
  const int T = layout.max_len;
  packed = MatF::Zero(layout.rows(), steps.front()->cols());
  for (size_t b = 0; b < steps.size(); ++b)
    packed.middleRows(static_cast<Eigen::Index>(b) * T, steps[b]->rows()) = *steps[b];
}

std::vector<GaussianEmbedding> ClaspModel::encode_texts(std::span<const std::string> texts) const {
  std::vector<GaussianEmbedding> out;
  constexpr size_t kChunk = 256;
  for (size_t s = 0; s < texts.size(); s += kChunk) {
    std::vector<std::vector<int>> toks;
    for (size_t i = s; i < std::min(texts.size(), s + kChunk); ++i) toks.push_back(tokens(texts[i]));
    GaussianOut<float> g;
    typename TextEncoderT<float>::Cache c;
    net_.text().forward(toks, g, c, nullptr);
    for (Eigen::Index i = 0; i < g.mu.rows(); ++i) out.push_back(row_embedding(g, i));
  }
  return out;
}

GaussianEmbedding ClaspModel::encode_text(std::string_view text) const {
  const std::string s(text);
  return encode_texts(std::span<const std::string>(&s, 1)).front();
}

std::vector<GaussianEmbedding> ClaspModel::encode_behaviours(
    std::span<const BehaviourInput> inputs) const {
  std::vector<GaussianEmbedding> out;
  constexpr size_t kChunk = 128;
  for (size_t s = 0; s < inputs.size(); s += kChunk) {
    std::vector<MatF> rows;
    for (size_t i = s; i < std::min(inputs.size(), s + kChunk); ++i)
      rows.push_back(step_rows(inputs[i].features, inputs[i].actions, inputs[i].steps));
    std::vector<const MatF*> ptrs;
    for (const auto& r : rows) ptrs.push_back(&r);
    MatF packed;
    SeqLayout layout;
    pack_steps(ptrs, packed, layout);
    GaussianOut<float> g;
    typename BehaviourEncoderT<float>::Cache c;
    net_.behaviour().forward(packed, layout, g, c, nullptr);
    for (Eigen::Index i = 0; i < g.mu.rows(); ++i) out.push_back(row_embedding(g, i));
  }
  return out;
}

GaussianEmbedding ClaspModel::encode_behaviour(std::span<const float> features,
                                               std::span<const float> actions, int T) const {
  const BehaviourInput in{features, actions, T};
  return encode_behaviours(std::span<const BehaviourInput>(&in, 1)).front();
}

}  // namespace clasp::models
