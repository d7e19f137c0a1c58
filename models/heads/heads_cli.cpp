#include "models/heads/heads_cli.h"

#include <CLI/CLI.hpp>
#include <memory>
#include <spdlog/spdlog.h>

#include "models/heads/heads_training.h"
#include "models/heads/joint_training.h"
#include "models/train/episode_data.h"

namespace clasp::heads {
namespace {

struct TrainArgs {
  std::string model, data, out, config, init;
  std::vector<std::string> only{"done"};
  uint64_t seed = 0;
  bool seed_given = false;
};

void run_train(const TrainArgs& a) {
  HeadsConfig cfg = HeadsConfig::load(a.config);
  if (a.seed_given) cfg.train.seed = a.seed;
  const auto model = models::ClaspModel::load(a.model);
  const auto data = sim::load_dataset(a.data);
  const auto eps = encode_episodes(model, data);
  const auto corpus = lm_corpus(cfg.train.lm_corpus, model.tokenizer(), data);
  spdlog::info("{} episodes, {} LM sentences ({} corpus), seed {}", eps.size(), corpus.size(),
               cfg.train.lm_corpus, cfg.train.seed);
  TrainStats st;
  Heads heads;
  if (a.init.empty()) {
    heads = train_heads(cfg, model, eps, corpus, &st, true);
  } else {
    heads = Heads::load(a.init);
    // One embedding pass for every stage named.
    for (const auto& stage : a.only) retrain_heads(heads, cfg, stage, model, eps, &st, true);
  }
  heads.save(a.out);
  spdlog::info("lm {:.3f} -> {:.3f}, caption {:.3f} -> {:.3f}, prior nll {:.3f} -> {:.3f}, "
               "policy {:.4f} -> {:.4f}, done {:.4f} -> {:.4f}; wrote {}",
               st.lm_loss_first, st.lm_loss, st.caption_loss_first, st.caption_loss,
               st.prior_nll_first, st.prior_nll, st.policy_loss_first, st.policy_loss,
               st.done_loss_first, st.done_loss, a.out);
}

void add_train(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  auto* c = app.add_subcommand("train", "train the heads on a frozen model");
  c->add_option("--model", a->model, "trained CLASP model")->required();
  c->add_option("--data", a->data, "training dataset directory")->required();
  c->add_option("--out", a->out, "output heads file")->required();
  c->add_option("--config", a->config, "heads config JSON (defaults if omitted)");
  c->add_option("--seed", a->seed, "training seed (overrides the config)")
      ->each([a](const std::string&) { a->seed_given = true; });
  c->add_option("--init", a->init, "trained heads (or a bundle) to keep but for the heads named by --only");
  c->add_option("--only", a->only, "with --init: the heads to (re)train from the config, in order (e.g. done,prior)")
      ->delimiter(',')
      ->check(CLI::IsMember({"done", "prior", "policy"}));
  c->callback([a] { run_train(*a); });
}

struct JointArgs {
  std::string clasp_config, heads_config, data, out;
  uint64_t seed = 0;
  bool seed_given = false;
  int threads = 1;
};

void run_joint(const JointArgs& a) {
  HeadsConfig cfg = HeadsConfig::load(a.heads_config);
  auto cc = models::ClaspConfig::load(a.clasp_config);
  if (a.seed_given) cfg.train.seed = cc.train.seed = a.seed;
  cc.train.threads = a.threads;
  const auto data = sim::load_dataset(a.data);
  CLASP_CHECK(!data.episodes.empty(), "dataset '", a.data, "' has no episodes");
  auto model = models::ClaspModel::create(cc, models::Tokenizer::build(models::all_phrasings(data)),
                                          data.episodes[0].feature_dim, cc.train.seed);
  spdlog::info("{} variant, betas align {} caption {} policy {}, {} episodes, seed {}", cc.variant,
               cfg.train.beta_align, cfg.train.beta_caption, cfg.train.beta_policy,
               data.episodes.size(), cc.train.seed);
  JointRun run;
  run.log_path = a.out + ".log.jsonl";
  std::vector<JointEpoch> epochs;
  TrainStats st;
  const auto heads = train_joint(model, cfg, data, run, &epochs, &st);
  save_bundle(model, heads, a.out);
  const auto& e = epochs.back();
  spdlog::info("epoch {}: align {:.3f} caption {:.3f} policy {:.4f}; lm {:.3f}, prior nll {:.2f}; wrote {}",
               e.epoch, e.align, e.caption, e.policy, st.lm_loss, st.prior_nll, a.out);
}

void add_joint(CLI::App& app) {
  auto a = std::make_shared<JointArgs>();
  auto* c = app.add_subcommand("joint", "train CLASP and the heads jointly into one model file");
  c->add_option("--config", a->clasp_config, "CLASP model/training config JSON")->required();
  c->add_option("--heads-config", a->heads_config, "heads config JSON (betas; defaults if omitted)");
  c->add_option("--data", a->data, "training dataset directory")->required();
  c->add_option("--out", a->out, "output model file (model + heads)")->required();
  c->add_option("--seed", a->seed, "training seed (overrides both configs)")
      ->each([a](const std::string&) { a->seed_given = true; });
  c->add_option("--threads", a->threads, "Eigen/OpenMP threads")->check(CLI::Range(1, 64));
  c->callback([a] { run_joint(*a); });
}

void add_bundle(CLI::App& app) {
  struct Args {
    std::string model, heads, out;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("bundle", "write a model and its heads as one model file");
  c->add_option("--model", a->model, "CLASP model file")->required();
  c->add_option("--heads", a->heads, "heads file trained on that model")->required();
  c->add_option("--out", a->out, "output model file")->required();
  c->callback([a] {
    save_bundle(models::ClaspModel::load(a->model), Heads::load(a->heads), a->out);
    spdlog::info("wrote {}", a->out);
  });
}

}  // namespace

void add_heads_commands(CLI::App& app) {
  add_train(app);
  add_joint(app);
  add_bundle(app);
}

}  // namespace clasp::heads
