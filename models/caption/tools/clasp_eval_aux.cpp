// clasp-eval-aux: trains the auxiliary heads on a frozen CLASP model and measures them.
//   clasp-eval-aux train    --model M --data DIR --out AUX [--config FILE] [--seed N]
//   clasp-eval-aux caption  --model M --aux AUX --data DIR [--beam N] [--max-length L] [--json]
//   clasp-eval-aux generate [--model M --aux AUX] --mode random|text|prior|demonstrator
//                           [--episodes N] [--split unseen|train] [--seed S] [--horizon H] [--json]
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "models/caption/aux_eval.h"
#include "models/caption/aux_train.h"

using namespace clasp;

int main(int argc, char** argv) {
  CLI::App app{"CLASP auxiliary heads: captioner, behaviour generator, behaviour prior"};
  app.require_subcommand(1);
  std::string model_path, data_dir, out_path, aux_path, config_path, mode = "text",
                                                                     split = "unseen";
  int beam = 5, max_length = 24, episodes = 200, horizon = 100;
  uint64_t seed = 1;
  bool as_json = false, seed_given = false;

  auto* train = app.add_subcommand("train", "train the heads on a frozen model");
  train->add_option("--model", model_path, "trained CLASP model")->required();
  train->add_option("--data", data_dir, "training dataset directory")->required();
  train->add_option("--out", out_path, "output heads file")->required();
  train->add_option("--config", config_path, "aux config JSON (defaults if omitted)");
  train->add_option("--seed", seed, "training seed (overrides the config)")
      ->each([&](const std::string&) { seed_given = true; });

  auto* caption = app.add_subcommand("caption", "caption accuracy (Table II)");
  caption->add_option("--model", model_path)->required();
  caption->add_option("--aux", aux_path)->required();
  caption->add_option("--data", data_dir, "dataset to caption (the unseen split)")->required();
  caption->add_option("--beam", beam, "beam width")->check(CLI::Range(1, 64));
  caption->add_option("--max-length", max_length)->check(CLI::Range(1, 64));
  caption->add_flag("--json", as_json);

  auto* gen = app.add_subcommand("generate", "useful-trajectory and success rates (Table III)");
  gen->add_option("--model", model_path);
  gen->add_option("--aux", aux_path);
  gen->add_option("--mode", mode)->check(CLI::IsMember({"random", "text", "prior", "demonstrator"}));
  gen->add_option("--episodes", episodes)->check(CLI::Range(1, 100000));
  gen->add_option("--split", split)->check(CLI::IsMember({"train", "unseen"}));
  gen->add_option("--seed", seed);
  gen->add_option("--horizon", horizon)->check(CLI::Range(1, 2000));
  gen->add_flag("--json", as_json);
  CLI11_PARSE(app, argc, argv);

  try {
    if (*train) {
      caption::AuxConfig cfg;
      cfg.lm.max_len = 40;
      if (!config_path.empty()) {
        std::ifstream in(config_path);
        CLASP_CHECK_CODE(in.good(), ErrorCode::kNotFound, "cannot open config ", config_path);
        cfg = caption::AuxConfig::from_json(nlohmann::json::parse(in));
      }
      if (seed_given) cfg.train.seed = seed;
      const auto model = models::ClaspModel::load(model_path);
      const auto data = sim::load_dataset(data_dir);
      const auto eps = caption::prepare_aux_episodes(model, data);
      std::vector<std::vector<int>> corpus;
      for (const auto& e : data.episodes)
        for (const auto& p : e.phrasings) corpus.push_back(model.tokenizer().encode(p, false, false));
      spdlog::info("{} episodes, {} LM sentences, seed {}", eps.size(), corpus.size(), cfg.train.seed);
      caption::AuxTrainStats st;
      const auto heads = caption::train_aux(cfg, model, eps, corpus, &st, true);
      heads.save(out_path);
      spdlog::info("lm {:.3f} -> {:.3f}, caption {:.3f} -> {:.3f}, prior nll {:.3f} -> {:.3f}, "
                   "policy {:.4f} -> {:.4f}; wrote {}",
                   st.lm_loss_first, st.lm_loss, st.caption_loss_first, st.caption_loss,
                   st.prior_nll_first, st.prior_nll, st.policy_loss_first, st.policy_loss, out_path);
    } else if (*caption) {
      const auto model = models::ClaspModel::load(model_path);
      const auto heads = caption::AuxHeads::load(aux_path);
      const auto ev = caption::evaluate_captions(model, heads, sim::load_dataset(data_dir), beam,
                                                 max_length);
      if (as_json) {
        std::cout << ev.to_json().dump() << "\n";
      } else {
        std::printf("caption accuracy %.1f%%  well-formed %.1f%%  (%d episodes, beam %d)\n",
                    100 * ev.accuracy(), 100 * ev.well_formed_share(), ev.episodes, beam);
      }
    } else if (*gen) {
      caption::GenerationOptions o;
      o.mode = caption::parse_generation_mode(mode);
      o.episodes = episodes;
      o.seed = seed;
      o.split = split;
      o.horizon = horizon;
      std::optional<models::ClaspModel> model;
      std::optional<caption::AuxHeads> heads;
      if (!model_path.empty()) model = models::ClaspModel::load(model_path);
      if (!aux_path.empty()) heads = caption::AuxHeads::load(aux_path);
      const auto ev = caption::evaluate_generation(model ? &*model : nullptr,
                                                   heads ? &*heads : nullptr, o);
      if (as_json) {
        auto j = ev.to_json();
        j["mode"] = mode;
        std::cout << j.dump() << "\n";
      } else {
        std::printf("%s: useful %.1f%%  success %.1f%%  (%d episodes, horizon %d)\n", mode.c_str(),
                    100 * ev.useful_rate(), 100 * ev.success_rate(), ev.episodes, horizon);
      }
    }
  } catch (const Error& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
