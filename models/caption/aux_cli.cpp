// The auxiliary heads' command line (models/caption/aux_cli.h): trains them on a frozen CLASP
// model and measures them. clasp-eval-aux is a thin main over it, and clasp-eval forwards its
// caption, generate, all and ablations subcommands to it.
//   clasp-eval-aux train    --model M --data DIR --out AUX [--config FILE] [--seed N]
//                           [--init HEADS --only done|prior|policy[,...]]   (keep HEADS, retrain
//                           the heads named, in order; policy: the policy and the done head)
//   clasp-eval-aux joint    --config CLASP.json --data DIR --out MODEL [--aux-config FILE] [--seed N]
//   clasp-eval-aux all      [--spec deploy/configs/results.json] [--train-missing] [--threads N]
//                           (docs/results.md, every table: models/caption/results_page.h)
//   clasp-eval-aux ablations --spec deploy/configs/tables.json --out DIR [--no-reuse] [--threads N]
//                           (Table (A): the total loss's ablations, models/caption/tables.h)
//   clasp-eval-aux bundle   --model M --aux AUX --out MODEL
//   clasp-eval-aux caption  --model M [--aux AUX] --data DIR [--beam N] [--max-length L] [--json]
//                           [--retrieve]   (nearest grammar phrasing in the aligned space)
//                           [--rerank W | --decoded]   (the n-best re-ranked in the aligned
//                           space | the beam's own best; default: the heads' "caption" section)
//                           [--well-formed-first 0|1]  (re-ranked: grammar instructions first;
//                           default: the heads' "caption" section)
//                           [--project T]  (decode from z_b projected onto the text embeddings)
//                           Reports the exact label, each field, well-formed, and "describes":
//                           the caption's command achieved by the behaviour (sim::label_describes)
//                           [--sheet PNG [--sheet-examples N]]  (contact sheet: truth | caption)
//                           [--examples N]  (per-episode verdicts in the JSON; default 20)
//   clasp-eval-aux probe    --model M --train DIR --data DIR [--k K] [--json]
//   clasp-eval-aux oracle   --train DIR --data DIR [--config FILE] [--beam N] [--json]
//   clasp-eval-aux imitate  --model M [--aux AUX] --data DIR [--json]
//   clasp-eval-aux generate [--model M [--aux AUX]] --mode random|text|prior|demonstrator
//                           [--episodes N] [--split unseen|train] [--seed S] [--horizon H] [--json]
//                           [--stop auto|none|done|oracle] [--stop-threshold P] [--stop-patience K]
//                           [--stop-hold 0|1] [--stop still --stop-action A] [--stop-align C]
//                           [--temperature T] [--normalise 0|1] [--sheet PNG [--sheet-examples N]]
//                           [--resample N] [--reject-done 0|1] [--min-action A]
//                           [--reach-steps K [--reach-distance M]]   (prior draws)
//                           [--prior-horizon H]   (prior-driven behaviours' own step budget)
//                           [--trace JSONL]   (per-episode diagnosis)
#include "models/caption/aux_cli.h"

#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "common/heap.h"
#include "models/caption/aux_eval.h"
#include "models/caption/aux_train.h"
#include "models/caption/joint_train.h"
#include "models/caption/results_page.h"
#include "models/caption/tables.h"
#include "models/train/episode_data.h"
#include "sim/tasks.h"

using namespace clasp;

namespace {
// generate --trace: one JSON line per episode; with a model, the grammar phrasing nearest to the
// followed z, its cosine, and whether that command's task already holds at s_0.
void write_traces(const std::string& path, const models::ClaspModel* model,
                  const std::vector<caption::GenerationTrace>& traces) {
  std::ofstream out(path);
  CLASP_CHECK_CODE(out.good(), ErrorCode::kIo, "cannot write ", path);
  std::optional<caption::PhrasingIndex> index;
  if (model) index = caption::PhrasingIndex::build(*model);
  for (const auto& t : traces) {
    nlohmann::json j = {{"index", t.index}, {"instruction", t.instruction},
                        {"family", sim::family_name(t.label.family)}, {"useful", t.useful},
                        {"success", t.success}, {"moved", t.moved}, {"pushed_off", t.pushed_off},
                        {"steps", t.steps}, {"stopped_at", t.stopped_at}, {"samples", t.samples},
                        {"done_p0", t.done_p0}, {"action0", t.action0},
                        {"mean_action", t.mean_action}, {"raw_norm", t.raw_norm},
                        {"reach", t.reach}, {"done_max", t.done_max},
                        {"useful_step", t.useful_step}, {"off_step", t.off_step},
                        {"align_end", t.align_end}};
    if (index && !t.z.empty()) {
      models::MatF z(1, static_cast<Eigen::Index>(t.z.size()));
      for (size_t d = 0; d < t.z.size(); ++d) z(0, static_cast<Eigen::Index>(d)) = t.z[d];
      const auto [best, cosine] = index->nearest(z);
      const auto& label = index->labels[static_cast<size_t>(best)];
      j["nearest"] = index->sentences[static_cast<size_t>(best)];
      j["nearest_cos"] = cosine;
      j["nearest_family"] = sim::family_name(label.family);
      try {  // a label may not fit this layout (e.g. a block off the board)
        j["nearest_done_at_start"] = sim::Task::from_label(label, t.start).succeeded(t.start);
      } catch (const Error&) {
        j["nearest_done_at_start"] = nullptr;
      }
    }
    out << j.dump() << "\n";
  }
  spdlog::info("wrote {} traces to {}", traces.size(), path);
}
}  // namespace

const std::vector<clasp::caption::ForwardedCommand>& clasp::caption::forwarded_eval_commands() {
  static const std::vector<ForwardedCommand> commands = {
      {"caption", "caption accuracy (Table II): clasp-eval-aux caption"},
      {"generate", "useful-trajectory and success rates (Table III): clasp-eval-aux generate"},
      {"all", "docs/results.md, every table from deploy/configs/results.json: clasp-eval-aux all"},
      {"ablations", "Table (A), the total loss's ablation runs of a spec: clasp-eval-aux ablations"}};
  return commands;
}

bool clasp::caption::is_forwarded_eval_command(const std::string& name) {
  for (const auto& c : forwarded_eval_commands())
    if (name == c.name) return true;
  return false;
}

int clasp::caption::run_aux_cli(int argc, char** argv, const std::string& program) {
  clasp::keep_freed_memory_for_reuse();  // caption and encode loops reuse their temporaries
  // Logs go to stderr, so that --json output on stdout stays parseable whatever is logged.
  spdlog::set_default_logger(spdlog::stderr_color_mt(program));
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
  std::string init_path;
  std::vector<std::string> only_stages{"done"};
  train->add_option("--init", init_path,
                    "trained heads (or a bundle) to keep but for the heads named by --only");
  train->add_option("--only", only_stages,
                    "with --init: the heads to (re)train from the config, in order (e.g. done,prior)")
      ->delimiter(',')
      ->check(CLI::IsMember({"done", "prior", "policy"}));

  std::string clasp_config_path;
  int threads = 1;
  auto* joint = app.add_subcommand("joint", "train CLASP and the heads jointly into one model file");
  joint->add_option("--config", clasp_config_path, "CLASP model/training config JSON")->required();
  joint->add_option("--aux-config", config_path, "aux config JSON (betas; defaults if omitted)");
  joint->add_option("--data", data_dir, "training dataset directory")->required();
  joint->add_option("--out", out_path, "output model file (model + heads)")->required();
  joint->add_option("--seed", seed, "training seed (overrides both configs)")
      ->each([&](const std::string&) { seed_given = true; });
  joint->add_option("--threads", threads, "Eigen/OpenMP threads")->check(CLI::Range(1, 64));

  std::string spec_path = "deploy/configs/results.json";
  bool train_missing = false;
  auto* all = app.add_subcommand("all", "docs/results.md: every table, regenerated from a results spec");
  all->add_option("--spec", spec_path, "results spec JSON (its paths relative to its \"root\")")
      ->capture_default_str();
  all->add_flag("--train-missing", train_missing,
                "first run the spec's command for every missing model or dataset (hours)");
  all->add_option("--threads", threads, "Eigen/OpenMP threads for Table (A)'s training")
      ->check(CLI::Range(1, 64));

  std::string tables_spec_path;
  bool no_reuse = false;
  auto* ablations = app.add_subcommand("ablations", "Table (A): joint runs of a tables spec, each term off in turn");
  ablations->add_option("--spec", tables_spec_path, "tables spec JSON (deploy/configs/tables.json)")->required();
  ablations->add_option("--out", out_path, "output directory (data/, runs/, results.md, PNGs)")->required();
  ablations->add_flag("--no-reuse", no_reuse, "regenerate data and retrain runs even if present");
  ablations->add_option("--threads", threads, "Eigen/OpenMP threads for training")->check(CLI::Range(1, 64));

  auto* bundle = app.add_subcommand("bundle", "write a model and its heads as one model file");
  bundle->add_option("--model", model_path)->required();
  bundle->add_option("--aux", aux_path)->required();
  bundle->add_option("--out", out_path)->required();

  auto* caption = app.add_subcommand("caption", "caption accuracy (Table II)");
  caption->add_option("--model", model_path)->required();
  caption->add_option("--aux", aux_path, "heads file (default: the heads bundled in --model)");
  caption->add_option("--data", data_dir, "dataset to caption (the unseen split)")->required();
  caption->add_option("--beam", beam, "beam width")->check(CLI::Range(1, 64));
  caption->add_option("--max-length", max_length)->check(CLI::Range(1, 64));
  caption->add_flag("--json", as_json);
  double rerank = -1;
  caption->add_option("--rerank", rerank,
                      "re-rank the beam's n-best by cos(z_b, text embedding) + W x mean token log-prob "
                      "(default: as the heads' \"caption\" section, the daemon's order)")
      ->check(CLI::Range(0.0, 100.0));
  double length_penalty = 1;
  caption->add_option("--length-penalty", length_penalty, "alpha of the beam's score log_prob / length^alpha")
      ->check(CLI::Range(0.0, 4.0));
  bool decoded = false;
  caption->add_flag("--decoded", decoded, "the beam's own best, whatever the heads' \"caption\" section says")
      ->excludes("--rerank");
  std::string caption_sheet_path;
  int caption_sheet_examples = 8;
  caption->add_option("--sheet", caption_sheet_path,
                      "contact sheet PNG of the first episodes (start with the truth | end with the caption)");
  caption->add_option("--sheet-examples", caption_sheet_examples)->check(CLI::Range(1, 64));
  int json_examples = 20;
  caption->add_option("--examples", json_examples, "per-episode verdicts in the JSON (first N episodes)")
      ->check(CLI::Range(0, 1000000));
  double project = 0;
  caption->add_option("--project", project,
                      "decode from z_b projected onto the grammar's text embeddings at temperature T")
      ->check(CLI::Range(1e-4, 10.0));
  int retrieved = 0;
  caption->add_option("--retrieved", retrieved,
                      "with re-ranking: the M grammar phrasings nearest to z_b join the beam's hypotheses, "
                      "scored by the decoder")
      ->check(CLI::Range(0, 1000))
      ->excludes("--decoded");
  int well_formed_first = -1;
  caption->add_option("--well-formed-first", well_formed_first,
                      "1: with re-ranking, captions the grammar parses first; 0: not; "
                      "default: as the heads' \"caption\" section")
      ->check(CLI::Range(0, 1))
      ->excludes("--decoded");
  bool retrieve = false;
  caption->add_flag("--retrieve", retrieve,
                    "no decoder: the grammar phrasing whose text embedding is nearest to z_b");

  std::string train_dir;
  int k = 10;
  auto* probe = app.add_subcommand("probe", "label fields a k-NN reads off behaviour embeddings");
  probe->add_option("--model", model_path)->required();
  probe->add_option("--train", train_dir, "labelled reference episodes")->required();
  probe->add_option("--data", data_dir, "episodes to classify")->required();
  probe->add_option("--k", k, "neighbours")->check(CLI::Range(1, 1000));
  probe->add_flag("--json", as_json);

  auto* oracle = app.add_subcommand(
      "oracle", "captioner ceiling: LM + mapper trained on perfect label embeddings");
  oracle->add_option("--train", train_dir, "training episodes")->required();
  oracle->add_option("--data", data_dir, "episodes to caption")->required();
  oracle->add_option("--config", config_path, "aux config JSON (LM and caption steps)");
  oracle->add_option("--beam", beam)->check(CLI::Range(1, 64));
  oracle->add_flag("--json", as_json);

  auto* imitate = app.add_subcommand("imitate", "the policy's imitation MSE on demonstrations");
  imitate->add_option("--model", model_path)->required();
  imitate->add_option("--aux", aux_path, "heads file (default: the heads bundled in --model)");
  imitate->add_option("--data", data_dir, "demonstrations (held out: the unseen split)")->required();
  imitate->add_flag("--json", as_json);

  auto* gen = app.add_subcommand("generate", "useful-trajectory and success rates (Table III)");
  gen->add_option("--model", model_path);
  gen->add_option("--aux", aux_path);
  gen->add_option("--mode", mode)->check(CLI::IsMember({"random", "text", "prior", "demonstrator"}));
  gen->add_option("--episodes", episodes)->check(CLI::Range(1, 100000));
  gen->add_option("--split", split)->check(CLI::IsMember({"train", "unseen"}));
  gen->add_option("--seed", seed);
  gen->add_option("--horizon", horizon)->check(CLI::Range(1, 2000));
  gen->add_flag("--json", as_json);
  std::string stop = "auto";
  double stop_threshold = 0, temperature = 0;
  int stop_patience = 0;
  gen->add_option("--stop", stop,
                  "when a behaviour ends: auto (the done head if the policy has one), none (the "
                  "horizon), done, oracle (the task's predicate: a diagnostic)")
      ->check(CLI::IsMember({"auto", "none", "done", "oracle", "still"}));
  double stop_action = 0;
  gen->add_option("--stop-action", stop_action, "--stop still: normalised action norm that counts as still")
      ->check(CLI::Range(1e-6, 10.0));
  gen->add_option("--stop-threshold", stop_threshold, "p(done) that holds still (default: the heads')")
      ->check(CLI::Range(1e-6, 1 - 1e-6));
  gen->add_option("--stop-patience", stop_patience, "firing steps in a row that end it (default: the heads')")
      ->check(CLI::Range(1, 1000));
  int stop_hold = -1;
  gen->add_option("--stop-hold", stop_hold, "1: hold still while the head fires, 0: act on (default: the heads')")
      ->check(CLI::Range(0, 1));
  int normalise = -1;
  gen->add_option("--normalise", normalise, "prior mode: 1 scales samples to unit length (default: the heads')")
      ->check(CLI::Range(0, 1));
  gen->add_option("--temperature", temperature, "prior mode: base-Gaussian scale (default: the heads')")
      ->check(CLI::Range(1e-6, 100.0));
  int resample = 0, reject_done = -1;
  double min_action = -1;
  gen->add_option("--resample", resample,
                  "prior mode: draws at most per command (default: the heads')")
      ->check(CLI::Range(1, 1000));
  gen->add_option("--reject-done", reject_done,
                  "prior mode: 1 redraws samples the done head calls done at s_0 (default: the "
                  "heads')")
      ->check(CLI::Range(0, 1));
  gen->add_option("--min-action", min_action,
                  "prior mode: redraw while |pi(z, s_0)| is below this (default: the heads')")
      ->check(CLI::Range(0.0, 10.0));
  int reach_steps = -1;
  double reach_distance = 0;
  gen->add_option("--reach-steps", reach_steps,
                  "prior mode: redraw unless the policy, imagined on the effector alone for this "
                  "many steps, comes near a block (default: the heads')")
      ->check(CLI::Range(0, 1000));
  gen->add_option("--reach-distance", reach_distance,
                  "prior mode: that distance, m (default: the heads')")
      ->check(CLI::Range(1e-4, 1.0));
  double stop_align = -1;
  gen->add_option("--stop-align", stop_align,
                  "a stop also needs cos(z_b of the behaviour so far, z) >= this; 0 = off "
                  "(default: the heads' done.align)")
      ->check(CLI::Range(0.0, 0.999));
  int prior_horizon = -1;
  gen->add_option("--prior-horizon", prior_horizon,
                  "prior mode: control steps per behaviour, 0 = --horizon (default: the heads' "
                  "prior.horizon)")
      ->check(CLI::Range(0, 100000));
  std::string sheet_path;
  int sheet_examples = 8;
  gen->add_option("--sheet", sheet_path, "contact sheet PNG of the first episodes (start | end)");
  gen->add_option("--sheet-examples", sheet_examples)->check(CLI::Range(1, 64));
  std::string trace_path;
  gen->add_option("--trace", trace_path,
                  "JSON lines, one per episode: outcome, p(done) and |action| at s_0, the nearest "
                  "grammar phrasing to z (text/prior modes)");
  CLI11_PARSE(app, argc, argv);

  try {
    auto aux_config = [&] {
      caption::AuxConfig cfg = caption::AuxConfig::from_json(nullptr);
      if (!config_path.empty()) {
        std::ifstream in(config_path);
        CLASP_CHECK_CODE(in.good(), ErrorCode::kNotFound, "cannot open config ", config_path);
        cfg = caption::AuxConfig::from_json(nlohmann::json::parse(in));
      }
      if (seed_given) cfg.train.seed = seed;
      return cfg;
    };
    // --aux defaults to the heads bundled in the model file.
    auto load_heads = [&] { return caption::AuxHeads::load(aux_path.empty() ? model_path : aux_path); };
    if (*joint) {
      const caption::AuxConfig cfg = aux_config();
      auto cc = models::ClaspConfig::load(clasp_config_path);
      if (seed_given) cc.train.seed = seed;
      cc.train.threads = threads;
      const auto data = sim::load_dataset(data_dir);
      CLASP_CHECK(!data.episodes.empty(), "dataset '", data_dir, "' has no episodes");
      auto model = models::ClaspModel::create(cc, models::Tokenizer::build(models::all_phrasings(data)),
                                              data.episodes[0].feature_dim, cc.train.seed);
      spdlog::info("{} variant, betas align {} caption {} policy {}, {} episodes, seed {}",
                   cc.variant, cfg.train.beta_align, cfg.train.beta_caption, cfg.train.beta_policy,
                   data.episodes.size(), cc.train.seed);
      caption::JointRun run;
      run.log_path = out_path + ".log.jsonl";
      std::vector<caption::JointEpoch> epochs;
      caption::AuxTrainStats st;
      const auto heads = caption::train_joint(model, cfg, data, run, &epochs, &st);
      caption::save_bundle(model, heads, out_path);
      const auto& e = epochs.back();
      spdlog::info("epoch {}: align {:.3f} caption {:.3f} policy {:.4f}; lm {:.3f}, prior nll "
                   "{:.2f}; wrote {}",
                   e.epoch, e.align, e.caption, e.policy, st.lm_loss, st.prior_nll, out_path);
    } else if (*all) {
      caption::ResultsOptions o;
      o.train_missing = train_missing;
      o.threads = threads;
      const auto spec = caption::ResultsSpec::load(spec_path);
      caption::run_results(spec, o);
      std::cout << "wrote " << spec.path(spec.doc) << "\n";
    } else if (*ablations) {
      caption::TablesOptions o;
      o.out_dir = out_path;
      o.reuse = !no_reuse;
      o.threads = threads;
      const auto r = caption::run_tables(caption::TablesSpec::load(tables_spec_path), o);
      std::cout << caption::tables_markdown(r);
    } else if (*bundle) {
      caption::save_bundle(models::ClaspModel::load(model_path), caption::AuxHeads::load(aux_path),
                           out_path);
      spdlog::info("wrote {}", out_path);
    } else if (*train) {
      const caption::AuxConfig cfg = aux_config();
      const auto model = models::ClaspModel::load(model_path);
      const auto data = sim::load_dataset(data_dir);
      const auto eps = caption::prepare_aux_episodes(model, data);
      const auto corpus = caption::lm_corpus(cfg.train.lm_corpus, model.tokenizer(), data);
      spdlog::info("{} episodes, {} LM sentences ({} corpus), seed {}", eps.size(), corpus.size(),
                   cfg.train.lm_corpus, cfg.train.seed);
      caption::AuxTrainStats st;
      caption::AuxHeads heads;
      if (init_path.empty()) {
        heads = caption::train_aux(cfg, model, eps, corpus, &st, true);
      } else {
        heads = caption::AuxHeads::load(init_path);
        // One embedding pass for every stage named.
        for (const auto& stage : only_stages) caption::retrain_heads(heads, cfg, stage, model, eps, &st, true);
      }
      heads.save(out_path);
      spdlog::info("lm {:.3f} -> {:.3f}, caption {:.3f} -> {:.3f}, prior nll {:.3f} -> {:.3f}, "
                   "policy {:.4f} -> {:.4f}, done {:.4f} -> {:.4f}; wrote {}",
                   st.lm_loss_first, st.lm_loss, st.caption_loss_first, st.caption_loss,
                   st.prior_nll_first, st.prior_nll, st.policy_loss_first, st.policy_loss,
                   st.done_loss_first, st.done_loss, out_path);
    } else if (*caption) {
      const auto model = models::ClaspModel::load(model_path);
      const auto data = sim::load_dataset(data_dir);
      caption::CaptionEval ev;
      bool grammar_first = false;
      if (retrieve) {
        ev = caption::retrieve_captions(model, data);
      } else {
        const auto heads = load_heads();
        // The daemon's order unless told otherwise: re-ranked when the heads say so.
        if (rerank < 0 && !decoded && heads.config.caption.enabled) rerank = heads.config.caption.lm_weight;
        caption::CaptionOptions o;
        o.beam = beam;
        o.max_length = max_length;
        o.length_penalty = length_penalty;
        if (rerank >= 0) o.rerank_lm_weight = rerank;
        grammar_first = well_formed_first < 0 ? rerank >= 0 && heads.config.caption.well_formed_first
                                              : well_formed_first == 1;
        o.well_formed_first = grammar_first;
        o.project_temperature = project;
        o.retrieved = retrieved;
        ev = caption::evaluate_captions(model, heads, data, o);
      }
      if (!caption_sheet_path.empty()) {
        caption::caption_sheet(ev, data, caption_sheet_examples,
                               "captions: " + model_path + " on " + data_dir, caption_sheet_path);
        if (!as_json) spdlog::info("wrote {}", caption_sheet_path);  // stdout stays JSON
      }
      if (as_json) {
        std::cout << ev.to_json(static_cast<size_t>(json_examples)).dump() << "\n";
      } else {
        std::printf("caption accuracy %.1f%%  well-formed %.1f%%  family %.1f%%  block %.1f%%  "
                    "target %.1f%%  describes the behaviour %.1f%% (chance %.2f%%)  (%d episodes, %s)\n",
                    100 * ev.accuracy(), 100 * ev.well_formed_share(), 100 * ev.share(ev.family),
                    100 * ev.share(ev.block), 100 * ev.share(ev.target), 100 * ev.share(ev.describes),
                    100 * ev.chance_describes_share(), ev.episodes,
                    retrieve ? "retrieval"
                             : ("beam " + std::to_string(beam) +
                                (rerank >= 0 ? ", re-ranked, LM weight " + std::to_string(rerank) : "") +
                                (grammar_first ? ", well-formed first" : "") +
                                (length_penalty != 1 ? ", alpha " + std::to_string(length_penalty) : "") +
                                (project > 0 ? ", projected, T " + std::to_string(project) : "") +
                                (retrieved > 0 ? ", " + std::to_string(retrieved) + " retrieved" : ""))
                                   .c_str());
      }
    } else if (*oracle) {
      const auto ev = caption::oracle_captions(aux_config(), sim::load_dataset(train_dir),
                                               sim::load_dataset(data_dir), beam, max_length);
      if (as_json) {
        std::cout << ev.to_json().dump() << "\n";
      } else {
        std::printf("oracle embeddings: caption accuracy %.1f%%  well-formed %.1f%%  family %.1f%%  "
                    "block %.1f%%  target %.1f%%  (%d episodes, beam %d)\n",
                    100 * ev.accuracy(), 100 * ev.well_formed_share(), 100 * ev.share(ev.family),
                    100 * ev.share(ev.block), 100 * ev.share(ev.target), ev.episodes, beam);
      }
    } else if (*imitate) {
      const auto model = models::ClaspModel::load(model_path);
      const auto ev = caption::evaluate_imitation(model, load_heads(), sim::load_dataset(data_dir));
      if (as_json) {
        std::cout << ev.to_json().dump() << "\n";
      } else {
        std::printf("policy imitation MSE %.4f (zero action %.4f) over %ld pairs of %d episodes\n",
                    ev.mse, ev.zero_mse, ev.pairs, ev.episodes);
        if (ev.has_done)
          std::printf("done head: accuracy %.1f%% (done states %.1f%%), recall %.1f%%, precision "
                      "%.1f%%, BCE %.4f\n",
                      100 * ev.done_accuracy, 100 * ev.done_share, 100 * ev.done_recall,
                      100 * ev.done_precision, ev.done_bce);
      }
    } else if (*probe) {
      const auto model = models::ClaspModel::load(model_path);
      const auto p = caption::probe_labels(model, sim::load_dataset(train_dir),
                                           sim::load_dataset(data_dir), k);
      if (as_json) {
        std::cout << p.to_json().dump() << "\n";
      } else {
        std::printf("%d-NN on z_b: label %.1f%%  family %.1f%%  block %.1f%%  target %.1f%%  (%d "
                    "episodes; the most-moved block is the label's in %.1f%%)\n",
                    k, 100 * p.label, 100 * p.family, 100 * p.block, 100 * p.target, p.episodes,
                    100 * p.most_moved_block);
      }
    } else if (*gen) {
      caption::GenerationOptions o;
      o.mode = caption::parse_generation_mode(mode);
      o.episodes = episodes;
      o.seed = seed;
      o.split = split;
      o.horizon = horizon;
      o.stop = caption::parse_stop_mode(stop);
      o.stop_threshold = stop_threshold;
      o.stop_patience = stop_patience;
      o.stop_hold = stop_hold;
      o.stop_still_action = stop_action;
      o.prior_temperature = temperature;
      o.prior_normalise = normalise;
      o.prior_resample = resample;
      o.prior_reject_done = reject_done;
      o.prior_min_action = min_action;
      o.prior_reach_steps = reach_steps;
      o.prior_reach_distance = reach_distance;
      o.prior_horizon = prior_horizon;
      o.stop_align = stop_align;
      std::optional<models::ClaspModel> model;
      std::optional<caption::AuxHeads> heads;
      if (!model_path.empty()) model = models::ClaspModel::load(model_path);
      if (!aux_path.empty() || (!model_path.empty() && caption::AuxHeads::bundled(model_path)))
        heads = load_heads();
      caption::GenerationSheet sheet(sheet_path.empty() ? 0 : sheet_examples);
      o.on_episode = sheet.recorder();
      std::vector<caption::GenerationTrace> traces;
      if (!trace_path.empty()) o.traces = &traces;
      const auto ev = caption::evaluate_generation(model ? &*model : nullptr,
                                                   heads ? &*heads : nullptr, o);
      if (!sheet_path.empty())
        sheet.write(mode + " generation, " + split + " split, seed " + std::to_string(seed) +
                        " (start | end)",
                    sheet_path);
      if (!trace_path.empty()) write_traces(trace_path, model ? &*model : nullptr, traces);
      if (as_json) {
        auto j = ev.to_json();
        j["mode"] = mode;
        std::cout << j.dump() << "\n";
      } else {
        std::printf("%s: useful %.1f%%  success %.1f%%  (at the end %.1f%%; pushed off %.1f%%, "
                    "nothing moved %.1f%%; stopped %.1f%%, mean %.1f steps; %d episodes, horizon "
                    "%d)\n",
                    mode.c_str(), 100 * ev.useful_rate(), 100 * ev.success_rate(),
                    100.0 * ev.final_success / ev.episodes, 100.0 * ev.pushed_off / ev.episodes,
                    100.0 * ev.still / ev.episodes, 100.0 * ev.stopped / ev.episodes,
                    static_cast<double>(ev.steps) / ev.episodes, ev.episodes, horizon);
      }
    }
  } catch (const Error& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
