#include "models/config.h"

#include <nlohmann/json.hpp>
#include <set>

#include "common/error.h"
#include "common/json_config.h"
#include "sim/state.h"

namespace clasp::models {

namespace {
using nlohmann::json;

void check_keys(const json& j, const char* where, const std::set<std::string>& allowed) {
  json_config::only_keys(j, "config", where, std::vector<std::string_view>(allowed.begin(), allowed.end()));
}

template <typename T>
void read(const json& j, const char* key, T& out) {
  json_config::read(j, "config", key, out);
}

struct Flag {
  const char* key;
  bool* value;
};

TransformerConfig read_tf(const json& j, const char* where, TransformerConfig t, int* extra,
                          const char* extra_key, std::initializer_list<Flag> flags = {},
                          std::initializer_list<const char*> other_keys = {}) {
  std::set<std::string> keys{"d_model", "layers", "heads", "ffn", "dropout", extra_key};
  for (const Flag& f : flags) keys.insert(f.key);
  keys.insert(other_keys.begin(), other_keys.end());
  check_keys(j, where, keys);
  for (const Flag& f : flags) read(j, f.key, *f.value);
  read(j, "d_model", t.d_model);
  read(j, "layers", t.layers);
  read(j, "heads", t.heads);
  read(j, "ffn", t.ffn);
  read(j, "dropout", t.dropout);
  read(j, extra_key, *extra);
  CLASP_CHECK(t.d_model > 0 && t.layers >= 0 && t.heads > 0 && t.d_model % t.heads == 0 &&
                  t.ffn > 0 && t.dropout >= 0 && t.dropout < 1,
              "config: bad transformer sizes in '", where, "'");
  return t;
}

json tf_json(const TransformerConfig& t) {
  return {{"d_model", t.d_model}, {"layers", t.layers}, {"heads", t.heads}, {"ffn", t.ffn},
          {"dropout", t.dropout}};
}

void read_text(const json& t, ClaspConfig& c) {
  c.text = read_tf(t, "text", c.text, &c.max_tokens, "max_tokens", {}, {"unk_dropout"});
  read(t, "unk_dropout", c.text_unk_dropout);
  CLASP_CHECK(c.text_unk_dropout >= 0 && c.text_unk_dropout < 1,
              "config: text.unk_dropout must be in [0, 1), got ", c.text_unk_dropout);
}

void read_behaviour(const json& b, ClaspConfig& c) {
  c.behaviour = read_tf(b, "behaviour", c.behaviour, &c.max_steps, "max_steps",
                        {{"deltas", &c.behaviour_deltas},
                         {"effector_relative", &c.behaviour_effector_relative},
                         {"block_tokens", &c.behaviour_block_tokens},
                         {"block_relations", &c.behaviour_block_relations}},
                        {"stride", "step_features"});
  read(b, "stride", c.behaviour_stride);
  read(b, "step_features", c.behaviour_step_features);
}

// The behaviour options that only work together (checked with or without a "behaviour" section).
void check_behaviour(const ClaspConfig& c) {
  CLASP_CHECK(c.behaviour_step_features == "all" || c.behaviour_step_features == "effector",
              "config: behaviour.step_features must be 'all' or 'effector', got '",
              c.behaviour_step_features, "'");
  CLASP_CHECK(c.behaviour_step_features == "all" ||
                  (c.behaviour_block_tokens && !c.behaviour_effector_relative),
              "config: behaviour.step_features 'effector' needs block_tokens (the blocks' only "
              "input) and excludes effector_relative");
  CLASP_CHECK(!c.behaviour_block_relations || c.behaviour_block_tokens,
              "config: behaviour.block_relations needs block_tokens (the rows they widen)");
  CLASP_CHECK(c.behaviour_stride >= 1 && c.behaviour_stride <= 64,
              "config: behaviour.stride must be in [1, 64], got ", c.behaviour_stride);
}

void read_head(const json& h, ClaspConfig& c) {
  check_keys(h, "head", {"hidden", "sigma", "normalize_mean", "sigma_init_raw",
                        "sigma_detach"});
  read(h, "hidden", c.head_hidden);
  read(h, "sigma", c.sigma);
  read(h, "normalize_mean", c.normalize_mean);
  read(h, "sigma_init_raw", c.sigma_init_raw);
  read(h, "sigma_detach", c.sigma_detach);
  CLASP_CHECK(c.sigma == "softplus" || c.sigma == "exp", "config: head.sigma must be softplus "
              "or exp");
  CLASP_CHECK(c.head_hidden > 0, "config: head.hidden must be positive");
}

void read_loss(const json& l, ClaspConfig& c) {
  check_keys(l, "loss", {"temperature", "learn_temperature", "kl_weight", "samples"});
  read(l, "temperature", c.temperature);
  read(l, "learn_temperature", c.learn_temperature);
  read(l, "kl_weight", c.kl_weight);
  read(l, "samples", c.samples);
  CLASP_CHECK(c.temperature > 0 && c.kl_weight >= 0, "config: bad loss values");
  CLASP_CHECK(c.samples >= 1 && c.samples <= 64, "config: loss.samples must be in [1, 64], got ",
              c.samples);
}

void check_train(const TrainConfig& tc) {
  CLASP_CHECK(tc.episodes >= 0, "config: train.episodes must be >= 0 (0 = all), got ",
              tc.episodes);
  parse_decay(tc.decay);
  CLASP_CHECK(tc.epochs >= 1 && tc.batch_size >= 2 && tc.lr > 0 && tc.threads >= 1 &&
                  tc.checkpoint_every >= 1 && tc.warmup_steps >= 0 && tc.length_buckets >= 0,
              "config: bad train values");
  CLASP_CHECK(tc.hard_negative_group >= 0 && tc.hard_negative_group <= tc.batch_size,
              "config: train.hard_negative_group must be in [0, batch_size], got ",
              tc.hard_negative_group);
  CLASP_CHECK(tc.length_buckets == 0 || tc.hard_negative_group == 0,
              "config: train.length_buckets and train.hard_negative_group cannot be combined");
}

TrainConfig read_train(const json& t, TrainConfig tc) {
  check_keys(t, "train", {"epochs", "batch_size", "lr", "min_lr_ratio", "warmup_steps", "decay",
                          "weight_decay", "clip_norm", "threads", "seed", "checkpoint_every",
                          "length_buckets", "hard_negative_group", "episodes",
                          "text_negatives", "text_negatives_after"});
  read(t, "epochs", tc.epochs);
  read(t, "batch_size", tc.batch_size);
  read(t, "lr", tc.lr);
  read(t, "min_lr_ratio", tc.min_lr_ratio);
  read(t, "warmup_steps", tc.warmup_steps);
  read(t, "decay", tc.decay);
  read(t, "weight_decay", tc.weight_decay);
  read(t, "clip_norm", tc.clip_norm);
  read(t, "threads", tc.threads);
  read(t, "seed", tc.seed);
  read(t, "checkpoint_every", tc.checkpoint_every);
  read(t, "length_buckets", tc.length_buckets);
  read(t, "hard_negative_group", tc.hard_negative_group);
  read(t, "episodes", tc.episodes);
  read(t, "text_negatives", tc.text_negatives);
  CLASP_CHECK(tc.text_negatives >= 0 && tc.text_negatives <= 16,
              "config: train.text_negatives must be in [0, 16], got ", tc.text_negatives);
  read(t, "text_negatives_after", tc.text_negatives_after);
  CLASP_CHECK(tc.text_negatives_after >= 0 && tc.text_negatives_after < tc.epochs,
              "config: train.text_negatives_after must be in [0, epochs), got ",
              tc.text_negatives_after);
  CLASP_CHECK(tc.text_negatives_after == 0 || tc.text_negatives > 0,
              "config: train.text_negatives_after needs train.text_negatives > 0");
  check_train(tc);
  return tc;
}
}  // namespace

int ClaspConfig::behaviour_step_feature_width(int feature_dim) const {
  return behaviour_step_features == "effector" ? 2 : feature_dim;
}

int ClaspConfig::behaviour_step_width(int feature_dim) const {
  const int f = behaviour_step_feature_width(feature_dim);
  return (behaviour_deltas ? 2 * f : f) +
         (behaviour_effector_relative ? 2 * sim::kNumBlocks : 0) + 2;
}

int ClaspConfig::behaviour_row_width(int feature_dim) const {
  return behaviour_step_width(feature_dim) + (behaviour_block_tokens ? kBlockTokenWidth : 0) +
         (behaviour_block_relations ? kBlockRelationWidth : 0);
}

ClaspNetConfig ClaspConfig::net_config(int vocab, int feature_dim) const {
  ClaspNetConfig c;
  GaussianHeadConfig h;
  h.hidden = head_hidden;
  h.embed_dim = embed_dim;
  h.sigma = sigma == "exp" ? SigmaKind::kExp : SigmaKind::kSoftplus;
  h.normalize_mean = normalize_mean;
  h.sigma_init_raw = sigma_init_raw;
  h.sigma_detach = sigma_detach;
  c.text.vocab = vocab;
  c.text.transformer = text;
  c.text.head = h;
  c.behaviour.in_dim = behaviour_row_width(feature_dim);
  c.behaviour.transformer = behaviour;
  c.behaviour.head = h;
  c.distributional = distributional();
  c.init_temperature = temperature;
  c.learn_temperature = learn_temperature;
  c.kl_weight = kl_weight;
  c.samples = samples;
  return c;
}

ClaspConfig ClaspConfig::from_json(const json& j) {
  ClaspConfig c;
  check_keys(j, "top level",
             {"variant", "embed_dim", "text", "behaviour", "head", "loss", "train", "comment"});
  read(j, "variant", c.variant);
  CLASP_CHECK(c.variant == "distributional" || c.variant == "deterministic",
              "config: variant must be 'distributional' or 'deterministic', got '", c.variant,
              "'");
  read(j, "embed_dim", c.embed_dim);
  CLASP_CHECK(c.embed_dim > 0 && c.embed_dim <= 4096, "config: bad embed_dim ", c.embed_dim);
  if (j.contains("text")) read_text(j["text"], c);
  if (j.contains("behaviour")) read_behaviour(j["behaviour"], c);
  check_behaviour(c);
  CLASP_CHECK(c.max_tokens >= 3 && c.max_steps >= 1, "config: max_tokens/max_steps too small");
  if (j.contains("head")) read_head(j["head"], c);
  if (j.contains("loss")) read_loss(j["loss"], c);
  if (j.contains("train")) c.train = read_train(j["train"], c.train);
  return c;
}

ClaspConfig ClaspConfig::load(const std::string& path) {
  return from_json(json_config::load_file(path, "config file"));
}

json ClaspConfig::to_json() const {
  // loss.samples, head.sigma_detach and behaviour.block_relations are written only when not at
  // their defaults, so a model trained without the options keeps the bytes of one trained before
  // the options existed.
  json t = tf_json(text);
  t["max_tokens"] = max_tokens;
  t["unk_dropout"] = text_unk_dropout;
  json b = tf_json(behaviour);
  b["max_steps"] = max_steps;
  b["deltas"] = behaviour_deltas;
  b["effector_relative"] = behaviour_effector_relative;
  b["stride"] = behaviour_stride;
  b["block_tokens"] = behaviour_block_tokens;
  b["step_features"] = behaviour_step_features;
  json j = {{"variant", variant},
            {"embed_dim", embed_dim},
            {"text", t},
            {"behaviour", b},
            {"head",
             {{"hidden", head_hidden}, {"sigma", sigma}, {"normalize_mean", normalize_mean},
              {"sigma_init_raw", sigma_init_raw}}},
            {"loss",
             {{"temperature", temperature}, {"learn_temperature", learn_temperature},
              {"kl_weight", kl_weight}}},
            {"train",
             {{"epochs", train.epochs}, {"batch_size", train.batch_size}, {"lr", train.lr},
              {"min_lr_ratio", train.min_lr_ratio}, {"warmup_steps", train.warmup_steps},
              {"decay", train.decay}, {"weight_decay", train.weight_decay},
              {"clip_norm", train.clip_norm}, {"threads", train.threads}, {"seed", train.seed},
              {"checkpoint_every", train.checkpoint_every},
              {"length_buckets", train.length_buckets},
              {"hard_negative_group", train.hard_negative_group},
              {"episodes", train.episodes}}}};
  if (samples != 1) j["loss"]["samples"] = samples;
  if (train.text_negatives != 0) j["train"]["text_negatives"] = train.text_negatives;
  if (train.text_negatives_after != 0)
    j["train"]["text_negatives_after"] = train.text_negatives_after;
  if (sigma_detach) j["head"]["sigma_detach"] = true;
  if (behaviour_block_relations) j["behaviour"]["block_relations"] = true;
  return j;
}

}  // namespace clasp::models
