#include "models/heads/heads_config.h"

#include <cmath>

#include "common/json_config.h"
#include "sim/state.h"

namespace clasp::heads {
namespace {

using nlohmann::json;

// The section-aware readers of common/json_config, named for this file's errors.
template <typename T>
void get(const json& j, const char* section, const char* key, T& out) {
  json_config::read(j, std::string("heads config: ") + section, key, out);
}

void only_keys(const json& j, const char* section, std::initializer_list<const char*> keys) {
  json_config::only_keys(j, "heads config", section, std::vector<std::string_view>(keys.begin(), keys.end()));
}

void read_lm(const json& s, HeadsConfig& c) {
  only_keys(s, "lm", {"dim", "layers", "heads", "ffn", "max_len", "dropout"});
  get(s, "lm", "dim", c.lm.dim);
  get(s, "lm", "layers", c.lm.layers);
  get(s, "lm", "heads", c.lm.heads);
  get(s, "lm", "ffn", c.lm.ffn_dim);
  get(s, "lm", "max_len", c.lm.max_len);
  get(s, "lm", "dropout", c.lm.dropout);
}

void read_mapper(const json& s, HeadsConfig& c) {
  only_keys(s, "mapper", {"prefix_len", "layers", "heads", "ffn"});
  get(s, "mapper", "prefix_len", c.mapper.prefix_len);
  get(s, "mapper", "layers", c.mapper.layers);
  get(s, "mapper", "heads", c.mapper.heads);
  get(s, "mapper", "ffn", c.mapper.ffn_dim);
}

// The prior's own net plus how generation draws from it and ends its rollouts.
void read_prior(const json& s, HeadsConfig& c) {
  only_keys(s, "prior", {"couplings", "hidden", "hidden_layers", "temperature", "normalise",
                         "standardise", "resample", "reject_done", "min_action",
                         "reach_steps", "reach_distance", "horizon", "stop_threshold",
                         "stop_patience"});
  get(s, "prior", "couplings", c.prior.couplings);
  get(s, "prior", "hidden", c.prior.hidden);
  get(s, "prior", "hidden_layers", c.prior.hidden_layers);
  get(s, "prior", "temperature", c.prior.temperature);
  get(s, "prior", "normalise", c.prior.normalise);
  get(s, "prior", "standardise", c.prior.standardise);
  get(s, "prior", "resample", c.prior_draw.resample);
  get(s, "prior", "reject_done", c.prior_draw.reject_done);
  get(s, "prior", "min_action", c.prior_draw.min_action);
  get(s, "prior", "reach_steps", c.prior_draw.reach_steps);
  get(s, "prior", "reach_distance", c.prior_draw.reach_distance);
  get(s, "prior", "horizon", c.prior_rollout.horizon);
  get(s, "prior", "stop_threshold", c.prior_rollout.stop_threshold);
  get(s, "prior", "stop_patience", c.prior_rollout.stop_patience);
}

void read_policy(const json& s, HeadsConfig& c) {
  only_keys(s, "policy", {"hidden", "layers"});
  get(s, "policy", "hidden", c.policy.hidden);
  get(s, "policy", "layers", c.policy.layers);
}

// The section's presence turns the done head on.
void read_done(const json& s, HeadsConfig& c) {
  only_keys(s, "done",
            {"hidden", "layers", "threshold", "patience", "hold", "features", "align", "rank"});
  c.done.enabled = true;
  get(s, "done", "hidden", c.done.hidden);
  get(s, "done", "layers", c.done.layers);
  get(s, "done", "threshold", c.done.threshold);
  get(s, "done", "patience", c.done.patience);
  get(s, "done", "hold", c.done.hold);
  get(s, "done", "features", c.done.features);
  get(s, "done", "align", c.done.align);
  get(s, "done", "rank", c.done.rank);
}

// Checked as soon as read, before the "train" section is.
void read_caption(const json& s, HeadsConfig& c) {
  only_keys(s, "caption", {"rerank", "rerank_lm_weight", "well_formed_first"});
  get(s, "caption", "rerank", c.caption.enabled);
  get(s, "caption", "rerank_lm_weight", c.caption.lm_weight);
  get(s, "caption", "well_formed_first", c.caption.well_formed_first);
  CLASP_CHECK(c.caption.enabled || !c.caption.well_formed_first,
              "heads config: caption.well_formed_first needs caption.rerank");
  CLASP_CHECK(std::isfinite(c.caption.lm_weight) && c.caption.lm_weight >= 0,
              "heads config: caption.rerank_lm_weight must be finite and >= 0, got ",
              c.caption.lm_weight);
}

void read_train(const json& s, HeadsTrainConfig& t) {
  only_keys(s, "train", {"lm_steps", "lm_corpus", "caption_steps", "caption_text_share",
                         "caption_text_corpus", "caption_noise", "caption_text_shift",
                         "caption_target", "prior_steps", "policy_steps",
                         "batch_size", "lr", "seed", "beta_align", "beta_caption",
                         "beta_policy", "policy_pairs", "policy_batch", "policy_lr",
                         "policy_sample_z", "policy_z", "policy_z_noise", "prior_z",
                         "prior_sample_z",
                         "dart_episodes", "dart_noise", "dart_seed", "dart_idle_steps",
                         "done_steps", "done_batch", "done_lr"});
  get(s, "train", "lm_steps", t.lm_steps);
  get(s, "train", "lm_corpus", t.lm_corpus);
  get(s, "train", "caption_steps", t.caption_steps);
  get(s, "train", "caption_text_share", t.caption_text_share);
  get(s, "train", "caption_text_corpus", t.caption_text_corpus);
  get(s, "train", "caption_noise", t.caption_noise);
  get(s, "train", "caption_text_shift", t.caption_text_shift);
  get(s, "train", "caption_target", t.caption_target);
  get(s, "train", "prior_steps", t.prior_steps);
  get(s, "train", "policy_steps", t.policy_steps);
  get(s, "train", "batch_size", t.batch_size);
  get(s, "train", "lr", t.lr);
  get(s, "train", "seed", t.seed);
  get(s, "train", "beta_align", t.beta_align);
  get(s, "train", "beta_caption", t.beta_caption);
  get(s, "train", "policy_pairs", t.policy_pairs);
  get(s, "train", "beta_policy", t.beta_policy);
  get(s, "train", "policy_batch", t.policy_batch);
  get(s, "train", "policy_lr", t.policy_lr);
  get(s, "train", "policy_sample_z", t.policy_sample_z);
  get(s, "train", "policy_z", t.policy_z);
  get(s, "train", "policy_z_noise", t.policy_z_noise);
  get(s, "train", "prior_z", t.prior_z);
  get(s, "train", "prior_sample_z", t.prior_sample_z);
  get(s, "train", "dart_episodes", t.dart_episodes);
  get(s, "train", "dart_noise", t.dart_noise);
  get(s, "train", "dart_seed", t.dart_seed);
  get(s, "train", "dart_idle_steps", t.dart_idle_steps);
  get(s, "train", "done_steps", t.done_steps);
  get(s, "train", "done_batch", t.done_batch);
  get(s, "train", "done_lr", t.done_lr);
}

void check_train(const HeadsTrainConfig& t) {
  CLASP_CHECK(t.prior_z == "behaviour" || t.prior_z == "text",
              "heads config: train.prior_z must be \"behaviour\" or \"text\", got \"", t.prior_z,
              "\"");
  CLASP_CHECK(t.policy_z == "text" || t.policy_z == "text+behaviour",
              "heads config: train.policy_z must be \"text\" or \"text+behaviour\", got \"",
              t.policy_z, "\"");
  CLASP_CHECK(t.lm_corpus == "train" || t.lm_corpus == "grammar",
              "heads config: train.lm_corpus must be \"train\" or \"grammar\", got \"", t.lm_corpus,
              "\"");
  CLASP_CHECK(t.caption_text_corpus == "train" || t.caption_text_corpus == "grammar",
              "heads config: train.caption_text_corpus must be \"train\" or \"grammar\", got \"",
              t.caption_text_corpus, "\"");
  CLASP_CHECK(t.caption_target == "instruction" || t.caption_target == "canonical",
              "heads config: train.caption_target must be \"instruction\" or \"canonical\", got \"",
              t.caption_target, "\"");
  CLASP_CHECK(t.caption_text_share >= 0 && t.caption_text_share <= 1 && t.caption_noise >= 0,
              "heads config: train.caption_text_share must be in [0, 1] and train.caption_noise >= 0, "
              "got ", t.caption_text_share, " / ", t.caption_noise);
  CLASP_CHECK(t.lm_steps >= 0 && t.caption_steps >= 0 && t.prior_steps >= 0 &&
                  t.policy_steps >= 0 && t.batch_size >= 1 && t.lr > 0 && t.beta_align >= 0 &&
                  t.beta_caption >= 0 && t.beta_policy >= 0 && t.policy_pairs >= 1 &&
                  t.policy_batch >= 1 && t.policy_lr >= 0 && t.policy_z_noise >= 0 &&
                  t.dart_episodes >= 0 &&
                  t.dart_noise >= 0 && t.dart_idle_steps >= 0 && t.done_steps >= 0 &&
                  t.done_batch >= 1 && t.done_lr >= 0,
              "heads config: train steps, betas, policy_lr, dart_*, done_lr must be >= 0, "
              "batch_size, policy_pairs, policy_batch, done_batch >= 1, lr > 0");
}

// The done head and the prior's draws and rollouts; stop rules and rejection need a done head.
void check_done_and_prior(const HeadsConfig& c) {
  CLASP_CHECK(c.done.features == "state" || c.done.features == "relations",
              "heads config: done.features must be \"state\" or \"relations\", got \"",
              c.done.features, "\"");
  CLASP_CHECK(c.done.rank >= 0, "heads config: done.rank must be >= 0, got ", c.done.rank);
  CLASP_CHECK(c.done.align >= 0 && c.done.align < 1,
              "heads config: done.align must be in [0, 1) (0: off), got ", c.done.align);
  CLASP_CHECK(c.done.threshold > 0 && c.done.threshold < 1 && c.done.patience >= 1 &&
                  c.done.hidden >= 1 && c.done.layers >= 2,
              "heads config: done.threshold must be in (0, 1), done.patience and done.hidden >= 1, "
              "done.layers >= 2");
  CLASP_CHECK(c.prior.temperature > 0, "heads config: prior.temperature must be > 0, got ",
              c.prior.temperature);
  CLASP_CHECK(c.prior_draw.resample >= 1 && c.prior_draw.min_action >= 0 &&
                  c.prior_draw.reach_steps >= 0 && c.prior_draw.reach_distance > 0,
              "heads config: prior.resample must be >= 1, prior.min_action and reach_steps >= 0, "
              "prior.reach_distance > 0");
  const auto& r = c.prior_rollout;
  CLASP_CHECK(r.horizon >= 0 && r.stop_patience >= 0 &&
                  (r.stop_threshold == 0 || (r.stop_threshold > 0 && r.stop_threshold < 1)),
              "heads config: prior.horizon and prior.stop_patience must be >= 0, "
              "prior.stop_threshold 0 (the done head's) or in (0, 1)");
  CLASP_CHECK((r.stop_threshold == 0 && r.stop_patience == 0) || c.done.enabled,
              "heads config: prior.stop_threshold / stop_patience need a done head (a \"done\" "
              "section)");
  CLASP_CHECK(!c.prior_draw.reject_done || c.done.enabled,
              "heads config: prior.reject_done needs a done head (a \"done\" section)");
}

}  // namespace

HeadsConfig HeadsConfig::from_json(const json& j) {
  HeadsConfig c;
  c.lm.max_len = 40;
  if (j.is_null()) return c;  // no config: every default
  only_keys(j, "aux", {"lm", "mapper", "prior", "policy", "done", "caption", "train"});
  if (j.contains("lm")) read_lm(j["lm"], c);
  if (j.contains("mapper")) read_mapper(j["mapper"], c);
  if (j.contains("prior")) read_prior(j["prior"], c);
  if (j.contains("policy")) read_policy(j["policy"], c);
  if (j.contains("done")) read_done(j["done"], c);
  if (j.contains("caption")) read_caption(j["caption"], c);
  if (j.contains("train")) read_train(j["train"], c.train);
  check_train(c.train);
  check_done_and_prior(c);
  return c;
}

HeadsConfig HeadsConfig::load(const std::string& path) {
  if (path.empty()) return from_json(nullptr);
  return from_json(json_config::load_file(path, "heads config"));
}

json HeadsConfig::to_json() const {
  json j{
      {"lm", {{"dim", lm.dim}, {"layers", lm.layers}, {"heads", lm.heads}, {"ffn", lm.ffn_dim},
              {"max_len", lm.max_len}, {"dropout", lm.dropout}}},
      {"mapper", {{"prefix_len", mapper.prefix_len}, {"layers", mapper.layers},
                  {"heads", mapper.heads}, {"ffn", mapper.ffn_dim}}},
      {"prior", {{"couplings", prior.couplings}, {"hidden", prior.hidden},
                 {"hidden_layers", prior.hidden_layers}, {"temperature", prior.temperature},
                 {"normalise", prior.normalise}, {"standardise", prior.standardise}}},
      {"policy", {{"hidden", policy.hidden}, {"layers", policy.layers}}},
      {"train", {{"lm_steps", train.lm_steps}, {"lm_corpus", train.lm_corpus},
                 {"caption_steps", train.caption_steps},
                 {"caption_text_share", train.caption_text_share},
                 {"caption_text_corpus", train.caption_text_corpus},
                 {"caption_noise", train.caption_noise},
                 {"caption_text_shift", train.caption_text_shift},
                 {"prior_steps", train.prior_steps}, {"policy_steps", train.policy_steps},
                 {"batch_size", train.batch_size}, {"lr", train.lr}, {"seed", train.seed},
                 {"beta_align", train.beta_align}, {"beta_caption", train.beta_caption},
                 {"beta_policy", train.beta_policy}, {"policy_pairs", train.policy_pairs},
                 {"policy_batch", train.policy_batch}, {"policy_lr", train.policy_lr},
                 {"policy_sample_z", train.policy_sample_z}, {"policy_z", train.policy_z},
                 {"policy_z_noise", train.policy_z_noise},
                 {"prior_z", train.prior_z}, {"prior_sample_z", train.prior_sample_z},
                 {"dart_episodes", train.dart_episodes}, {"dart_noise", train.dart_noise},
                 {"dart_seed", train.dart_seed}, {"dart_idle_steps", train.dart_idle_steps},
                 {"done_steps", train.done_steps}, {"done_batch", train.done_batch},
                 {"done_lr", train.done_lr}}}};
  if (train.caption_target != "instruction")  // written only when not the paper's, as below
    j["train"]["caption_target"] = train.caption_target;
  if (prior_draw.any()) {  // written only when used: heads without them keep their files
    j["prior"]["resample"] = prior_draw.resample;
    j["prior"]["reject_done"] = prior_draw.reject_done;
    j["prior"]["min_action"] = prior_draw.min_action;
    j["prior"]["reach_steps"] = prior_draw.reach_steps;
    j["prior"]["reach_distance"] = prior_draw.reach_distance;
  }
  if (prior_rollout.any()) {  // likewise
    j["prior"]["horizon"] = prior_rollout.horizon;
    j["prior"]["stop_threshold"] = prior_rollout.stop_threshold;
    j["prior"]["stop_patience"] = prior_rollout.stop_patience;
  }
  if (caption.enabled)  // written only when on, likewise
    j["caption"] = {{"rerank", true}, {"rerank_lm_weight", caption.lm_weight}};
  if (caption.well_formed_first) j["caption"]["well_formed_first"] = true;  // likewise
  if (done.enabled)
    j["done"] = {{"hidden", done.hidden}, {"layers", done.layers}, {"threshold", done.threshold},
                 {"patience", done.patience}, {"hold", done.hold}};
  if (done.enabled && done.features != "state")  // written only when used, as above
    j["done"]["features"] = done.features;
  if (done.enabled && done.align != 0) j["done"]["align"] = done.align;
  if (done.enabled && done.rank != 0) j["done"]["rank"] = done.rank;
  return j;
}


}  // namespace clasp::heads
