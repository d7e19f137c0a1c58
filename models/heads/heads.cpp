#include "models/heads/heads.h"

#include "models/core/checkpoint.h"
#include "sim/state.h"

namespace clasp::heads {

using nlohmann::json;
Heads Heads::create(HeadsConfig c, int vocab, int z_dim) {
  CLASP_CHECK(vocab > caption::kEosToken && z_dim > 0, "heads: vocab ", vocab, ", z_dim ", z_dim);
  c.lm.vocab = vocab;
  c.mapper.z_dim = z_dim;
  c.mapper.dim = c.lm.dim;
  c.prior.dim = z_dim;
  c.prior.cond_dim = sim::kStateDim;
  c.policy.z_dim = z_dim;
  c.policy.state_dim = sim::kStateDim;
  Rng rng(c.train.seed * 7919 + 17);
  Heads h;
  h.config = c;
  h.lm = caption::CausalLm("aux.lm", c.lm, rng);
  h.mapper = caption::Mapper("aux.mapper", c.mapper, rng);
  h.prior = prior::RealNvp("aux.prior", c.prior, rng);
  h.policy = policy::Policy("aux.policy", c.policy, rng);
  if (c.done.enabled) {  // its own stream: the others initialise as in heads without it
    h.config.done.z_dim = z_dim;
    h.config.done.state_dim = sim::kStateDim;
    Rng done_rng(c.train.seed * 7919 + 29);
    h.done = policy::DoneHead("aux.done", h.config.done, done_rng);
  }
  return h;
}

models::ParamList<float> Heads::params() {
  models::ParamList<float> p;
  lm.collect(p);
  mapper.collect(p);
  prior.collect(p);
  policy.collect(p);
  if (config.done.enabled) done.collect(p);
  return p;
}

namespace {
json heads_meta(const HeadsConfig& config) {
  return json{{"kind", "clasp-aux"},
              {"config", config.to_json()},
              {"vocab", config.lm.vocab},
              {"z_dim", config.mapper.z_dim}};
}

json parse_meta(const models::Checkpoint& ck, const std::string& path) {
  try {
    return json::parse(ck.meta_json);
  } catch (const json::exception& e) {
    throw Error(ErrorCode::kCorrupt, detail::concat(path, ": bad metadata: ", e.what()));
  }
}
}  // namespace

void Heads::save(const std::string& path) const {
  models::Checkpoint ck;
  ck.meta_json = heads_meta(config).dump();
  ck.add_params(const_cast<Heads*>(this)->params(), false);
  ck.save(path);
}

bool Heads::bundled(const std::string& path) {
  const json meta = parse_meta(models::Checkpoint::load(path), path);
  return meta.is_object() && meta.value("format", "") == "clasp-model" && meta.contains("aux");
}

void save_bundle(const models::ClaspModel& model, const Heads& heads, const std::string& path) {
  CLASP_CHECK(heads.config.lm.vocab == model.tokenizer().size() &&
                  heads.config.mapper.z_dim == model.embed_dim(),
              "bundle: heads for vocabulary ", heads.config.lm.vocab, " / width ",
              heads.config.mapper.z_dim, " do not match the model (", model.tokenizer().size(),
              " / ", model.embed_dim(), ")");
  model.save(path);  // the model's own format, then the heads added to the same file
  models::Checkpoint ck = models::Checkpoint::load(path);
  json meta = parse_meta(ck, path);
  meta["aux"] = heads_meta(heads.config);
  ck.meta_json = meta.dump();
  ck.add_params(const_cast<Heads&>(heads).params(), false);
  ck.save(path);
}

Heads Heads::load(const std::string& path) {
  const models::Checkpoint ck = models::Checkpoint::load(path);
  json meta = parse_meta(ck, path);
  if (meta.is_object() && meta.value("format", "") == "clasp-model") {
    CLASP_CHECK_CODE(meta.contains("aux"), ErrorCode::kCorrupt, path,
                     ": a model file without auxiliary heads");
    meta = meta["aux"];
  }
  CLASP_CHECK_CODE(meta.is_object() && meta.value("kind", "") == "clasp-aux", ErrorCode::kCorrupt,
                   path, ": not an auxiliary-heads file (kind '",
                   meta.is_object() ? meta.value("kind", "") : "", "')");
  Heads h = create(HeadsConfig::from_json(meta.at("config")), meta.at("vocab").get<int>(),
                      meta.at("z_dim").get<int>());
  ck.load_params(h.params(), false);
  return h;
}

}  // namespace clasp::heads
