// clasp-train --config FILE --data DIR --out MODEL [--seed N] [--resume MODEL] [--val DIR]
// Trains a CLASP model (tokenizer built from the training split) and writes MODEL, MODEL.log.jsonl
// (one JSON line per epoch) and MODEL.curves.png. Deterministic for a seed and thread count.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "models/train/trainer.h"

int main(int argc, char** argv) {
  CLI::App app{"clasp-train: contrastive training of the CLASP text and behaviour encoders"};
  std::string config_path, data_dir, out_path, resume, val_dir;
  int64_t seed = -1;
  int threads = 0;
  bool quiet = false;
  app.add_option("--config", config_path, "model/training config JSON")->required();
  app.add_option("--data", data_dir, "training dataset directory (clasp-sim generate)")->required();
  app.add_option("--out", out_path, "output model file")->required();
  app.add_option("--seed", seed, "training seed (overrides train.seed)");
  app.add_option("--resume", resume, "continue from this model file (written by clasp-train)");
  app.add_option("--val", val_dir, "validation dataset directory (loss per epoch)");
  app.add_option("--threads", threads, "override train.threads");
  app.add_flag("--quiet", quiet, "no progress bar");
  CLI11_PARSE(app, argc, argv);
  try {
    using namespace clasp::models;
    ClaspConfig config = ClaspConfig::load(config_path);
    if (seed >= 0) config.train.seed = static_cast<uint64_t>(seed);
    if (threads > 0) config.train.threads = threads;
    clasp::sim::Dataset data = clasp::sim::load_dataset(data_dir);
    CLASP_CHECK(!data.episodes.empty(), "dataset '", data_dir, "' has no episodes");
    if (const int n = config.train.episodes; n > 0) {
      CLASP_CHECK(static_cast<size_t>(n) <= data.episodes.size(), "config train.episodes ", n,
                  " exceeds the ", data.episodes.size(), " episodes of '", data_dir, "'");
      data.episodes.resize(static_cast<size_t>(n));  // before the tokenizer sees the corpus
    }
    ClaspModel model;
    if (!resume.empty()) {
      model = ClaspModel::load(resume);
      model.restore_moments(resume);
      spdlog::info("resuming {} at epoch {}", resume, model.train_state().value("epoch", 0));
    } else {
      const auto corpus = all_phrasings(data);
      model = ClaspModel::create(config, Tokenizer::build(corpus), data.episodes[0].feature_dim,
                                 config.train.seed);
    }
    const auto train = prepare_episodes(model, data, /*successful_only=*/true);
    if (train.size() < data.episodes.size())
      spdlog::info("left out {} failed demonstrations", data.episodes.size() - train.size());
    std::vector<PreparedEpisode> val;
    if (!val_dir.empty()) val = prepare_episodes(model, clasp::sim::load_dataset(val_dir));
    spdlog::info("{} variant, vocab {}, {} train episodes, embed_dim {}", model.config().variant,
                 model.tokenizer().size(), train.size(), model.embed_dim());
    TrainRun run;
    run.out_path = out_path;
    run.log_path = out_path + ".log.jsonl";
    run.curve_path = out_path + ".curves.png";
    run.progress = !quiet;
    const auto stats = train_clasp(model, train, val.empty() ? nullptr : &val, run);
    if (!stats.empty())
      spdlog::info("done: epoch {} loss {:.4f} val {:.4f} tau {:.4f}; wrote {}", stats.back().epoch,
                   stats.back().loss, stats.back().val_loss, stats.back().temperature, out_path);
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
