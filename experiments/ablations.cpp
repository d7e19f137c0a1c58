#include "experiments/ablations.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>

#include "common/json_config.h"
#include "experiments/caption_eval.h"
#include "experiments/generation_eval.h"
#include "experiments/imitation_eval.h"
#include "experiments/seed_stats.h"
#include "models/heads/joint_training.h"
#include "models/eval/retrieval.h"
#include "models/train/episode_data.h"
#include "sim/generate.h"
#include "sim/split.h"

namespace clasp::experiments {

using nlohmann::json;
namespace fs = std::filesystem;
using heads::JointEpoch;
using heads::JointRun;
using heads::train_joint;
using heads::save_bundle;
using heads::retrain_heads;
using heads::train_heads;
using heads::encode_episodes;
using heads::lm_corpus;


namespace {

void only_keys(const json& j, const char* where, std::initializer_list<const char*> keys) {
  json_config::only_keys(j, "tables spec", where, std::vector<std::string_view>(keys.begin(), keys.end()));
}

template <typename T>
void get(const json& j, const char* key, T& out) {
  json_config::read(j, "tables spec", key, out);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

sim::Dataset ensure_dataset(const std::string& dir, sim::Split split, const TablesSpec::Split& s,
                            bool reuse) {
  if (reuse && fs::exists(fs::path(dir) / "episodes.bin")) return sim::load_dataset(dir);
  sim::GenerateConfig gc;
  gc.split = split;
  gc.episodes = s.episodes;
  gc.seed = s.seed;
  spdlog::info("generating {} {} episodes (seed {}) into {}", s.episodes, sim::split_name(split),
               s.seed, dir);
  sim::Dataset d = sim::generate_dataset(gc, sim::make_true_state_features);
  sim::save_dataset(dir, d);
  return d;
}

json generation_json(const GenerationEval& g) { return g.to_json(); }

// A run's CLASP config: its file with the spec's merge patch applied.
models::ClaspConfig run_config(const TablesSpec& spec, const TablesSpec::Run& run) {
  json j = json_config::load_file(run.config, "CLASP config");
  if (!spec.clasp.is_null()) j.merge_patch(spec.clasp);
  return models::ClaspConfig::from_json(j);
}

// Trains (or reuses) one run at one seed and returns the bundle path.
std::string train_run(const TablesSpec& spec, const TablesSpec::Run& run, uint64_t seed,
                      const sim::Dataset& train, const TablesOptions& o, json& record) {
  const std::string path = run_bundle(o.out_dir, run, seed);
  if (o.reuse && fs::exists(path)) {
    record["trained"] = false;
    return path;
  }
  auto cc = run_config(spec, run);
  cc.train.seed = seed;
  cc.train.threads = o.threads;
  cc.train.epochs = spec.epochs;
  heads::HeadsConfig ac = heads::HeadsConfig::from_json(spec.aux);
  ac.train.seed = seed;
  ac.train.beta_align = run.beta_align;
  ac.train.beta_caption = run.beta_caption;
  ac.train.beta_policy = run.beta_policy;
  auto model = models::ClaspModel::create(
      cc, models::Tokenizer::build(models::all_phrasings(train)), train.episodes[0].feature_dim,
      seed);
  spdlog::info("run {} seed {}: {} betas {}/{}/{}, {} epochs", run.name, seed, cc.variant,
               run.beta_align, run.beta_caption, run.beta_policy, cc.train.epochs);
  const auto t0 = std::chrono::steady_clock::now();
  JointRun jr;
  jr.log_path = path + ".log.jsonl";
  jr.progress = o.progress;
  std::vector<JointEpoch> epochs;
  heads::TrainStats st;
  // The done head is not in the paper's total loss: it is trained after the joint run, on the
  // final (frozen) encoder, as clasp-heads train does for the shipped heads.
  heads::HeadsConfig joint = ac;
  joint.done.enabled = false;
  heads::Heads heads = train_joint(model, joint, train, jr, &epochs, &st);
  if (run.beta_caption == 0 || run.beta_policy == 0 || ac.done.enabled) {  // post-hoc heads
    const auto eps = heads::encode_episodes(model, train);
    if (run.beta_caption == 0)
      train_caption_head(heads, model.distributional(), eps, &st, o.progress, {},
                         caption_target_fn(ac.train, model.tokenizer()));
    if (run.beta_policy == 0) train_policy_head(heads, model.distributional(), eps, &st, o.progress);
    if (ac.done.enabled) retrain_heads(heads, ac, "done", model, eps, &st, o.progress);
  }
  fs::create_directories(fs::path(path).parent_path());
  save_bundle(model, heads, path);
  record["trained"] = true;
  record["train_seconds"] = seconds_since(t0);
  return path;
}

}  // namespace

namespace {

// Aggregates: mean and sample sd of a per-seed figure.
json stats_of(const std::vector<double>& v) {
  const SeedStats st = seed_stats(v);
  return {{"mean", st.mean}, {"sd", st.sd}, {"n", v.size()}, {"values", v}};
}

}  // namespace

TablesSpec TablesSpec::load(const std::string& path) {
  const json j = json_config::load_file(path, "tables spec");
  only_keys(j, "spec",
            {"comment", "train", "unseen", "seeds", "epochs", "clasp", "aux", "runs", "eval"});
  TablesSpec s;
  for (auto [key, split] : {std::pair{"train", &s.train}, std::pair{"unseen", &s.unseen}})
    if (j.contains(key)) {
      only_keys(j[key], key, {"episodes", "seed"});
      get(j[key], "episodes", split->episodes);
      get(j[key], "seed", split->seed);
      CLASP_CHECK(split->episodes >= 2, "tables spec: ", key, ".episodes must be >= 2");
    }
  get(j, "seeds", s.seeds);
  get(j, "epochs", s.epochs);
  if (j.contains("aux")) s.aux = j["aux"];
  if (j.contains("clasp")) s.clasp = j["clasp"];
  heads::HeadsConfig::from_json(s.aux);  // validates
  CLASP_CHECK(!s.seeds.empty() && s.epochs >= 1, "tables spec: seeds must be non-empty, epochs >= 1");
  const fs::path dir = fs::path(path).parent_path();
  CLASP_CHECK(j.contains("runs") && j["runs"].is_array() && !j["runs"].empty(),
              "tables spec: 'runs' must be a non-empty array");
  for (const auto& r : j["runs"]) {
    only_keys(r, "runs[]", {"name", "config", "betas", "seeds", "comment"});
    Run run;
    get(r, "name", run.name);
    get(r, "config", run.config);
    get(r, "seeds", run.seeds);
    CLASP_CHECK(!run.name.empty() && !run.config.empty(), "tables spec: a run needs a name and a config");
    if (fs::path(run.config).is_relative()) run.config = (dir / run.config).string();
    run_config(s, run);  // validates now, not an hour later
    if (r.contains("betas")) {
      std::vector<double> b;
      get(r, "betas", b);
      CLASP_CHECK(b.size() == 3 && b[0] >= 0 && b[1] >= 0 && b[2] >= 0 && b[0] + b[1] + b[2] > 0,
                  "tables spec: run ", run.name, ": betas must be 3 non-negative numbers, not all 0");
      run.beta_align = b[0];
      run.beta_caption = b[1];
      run.beta_policy = b[2];
    }
    s.runs.push_back(std::move(run));
  }
  if (j.contains("eval")) {
    const json& e = j["eval"];
    only_keys(e, "eval", {"beam", "max_length", "generation_episodes", "horizon", "gallery",
                          "galleries", "sheet_examples"});
    get(e, "beam", s.beam);
    get(e, "max_length", s.max_length);
    get(e, "generation_episodes", s.generation_episodes);
    get(e, "horizon", s.horizon);
    get(e, "gallery", s.gallery);
    get(e, "galleries", s.galleries);
    get(e, "sheet_examples", s.sheet_examples);
    CLASP_CHECK(s.beam >= 1 && s.max_length >= 1 && s.generation_episodes >= 1 && s.horizon >= 1 &&
                    s.galleries >= 1 && s.sheet_examples >= 0,
                "tables spec: eval values must be positive");
  }
  return s;
}

std::string run_bundle(const std::string& out_dir, const TablesSpec::Run& run, uint64_t seed) {
  return (fs::path(out_dir) / "runs" / (run.name + "-s" + std::to_string(seed) + ".model")).string();
}

std::vector<std::string> run_bundles(const TablesSpec& spec, const std::string& out_dir) {
  std::vector<std::string> paths;
  for (const auto& run : spec.runs)
    for (uint64_t seed : run.seeds.empty() ? spec.seeds : run.seeds)
      paths.push_back(run_bundle(out_dir, run, seed));
  return paths;
}

namespace {

// The results' skeleton: the spec's budget, no runs yet.
json tables_skeleton(const TablesSpec& spec) {
  return {{"spec",
           {{"train", {{"episodes", spec.train.episodes}, {"seed", spec.train.seed}}},
            {"unseen", {{"episodes", spec.unseen.episodes}, {"seed", spec.unseen.seed}}},
            {"epochs", spec.epochs},
            {"beam", spec.beam},
            {"generation_episodes", spec.generation_episodes},
            {"horizon", spec.horizon},
            {"gallery", spec.gallery},
            {"galleries", spec.galleries}}},
          {"runs", json::array()},
          {"baselines", json::object()}};
}

// Random exploration and the demonstrator at every seed of the spec.
json baseline_generations(const TablesSpec& spec, GenerationOptions& go) {
  json baselines = json::object();
  for (auto mode : {GenerationMode::kRandom, GenerationMode::kDemonstrator}) {
    json per = json::array();
    for (uint64_t seed : spec.seeds) {
      go.seed = seed;
      go.mode = mode;
      auto g = generation_json(evaluate_generation(nullptr, nullptr, go));
      g["seed"] = seed;
      per.push_back(g);
    }
    baselines[mode == GenerationMode::kRandom ? "random" : "demonstrator"] = per;
  }
  return baselines;
}

json retrieval_json(const models::ClaspModel& model, const sim::Dataset& unseen, const TablesSpec& spec,
                    uint64_t seed) {
  models::RetrievalOptions ro;
  ro.gallery = spec.gallery;
  ro.galleries = spec.galleries;
  ro.seed = seed;
  const auto rr = models::evaluate_retrieval(models::embed_split(model, unseen), ro);
  return {{"text_r1", rr.text_to_behaviour_strict.r1},
          {"text_r5", rr.text_to_behaviour_strict.r5},
          {"behaviour_r1", rr.behaviour_to_text_strict.r1},
          {"behaviour_r5", rr.behaviour_to_text_strict.r5}};
}

// What one run's training seed needs beyond the spec: the datasets, the options and whether
// the contact sheets (the first evaluated run's) are written.
struct RunContext {
  const sim::Dataset& train;
  const sim::Dataset& unseen;
  const TablesOptions& o;
  const fs::path& out;
  GenerationOptions& go;
  bool& sheets_done;
};

// Trains (or reuses) one run at one seed and measures its retrieval, captions and generation.
json evaluate_run_seed(const TablesSpec& spec, const TablesSpec::Run& run, uint64_t seed, RunContext& c) {
  json rec = {{"seed", seed}};
  const std::string path = train_run(spec, run, seed, c.train, c.o, rec);
  const auto t0 = std::chrono::steady_clock::now();
  const auto model = models::ClaspModel::load(path);
  const auto heads = heads::Heads::load(path);
  rec["variant"] = model.config().variant;
  rec["retrieval"] = retrieval_json(model, c.unseen, spec, seed);
  const auto ce = evaluate_captions(model, heads, c.unseen, spec.beam, spec.max_length);
  rec["caption"] = ce.to_json(6);
  c.go.seed = seed;
  GenerationSheet sheet(c.sheets_done ? 0 : spec.sheet_examples);
  for (auto mode : {GenerationMode::kText, GenerationMode::kPrior}) {
    c.go.mode = mode;
    c.go.on_episode = mode == GenerationMode::kText ? sheet.recorder() : nullptr;
    rec[mode == GenerationMode::kText ? "text" : "prior"] = generation_json(evaluate_generation(&model, &heads, c.go));
  }
  if (!c.sheets_done && spec.sheet_examples > 0) {
    caption_sheet(ce, c.unseen, spec.sheet_examples,
                  "captions of unseen behaviours: " + run.name + ", seed " + std::to_string(seed) +
                      " (start | end + caption)",
                  (c.out / "captions.png").string());
    sheet.write("text-conditioned generation on unseen layouts: " + run.name + ", seed " +
                    std::to_string(seed) + " (start | end)",
                (c.out / "generated.png").string());
    c.sheets_done = true;
  }
  rec["eval_seconds"] = seconds_since(t0);
  spdlog::info("{} seed {}: caption {:.1f}% (family {:.1f}, block {:.1f}, target {:.1f}; "
               "describes the behaviour {:.1f}), text useful {:.1f}% success {:.1f}%, "
               "prior useful {:.1f}%, t->b R@1 {:.1f}",
               run.name, seed, 100 * ce.accuracy(), 100 * ce.share(ce.family),
               100 * ce.share(ce.block), 100 * ce.share(ce.target), 100 * ce.share(ce.describes),
               100 * rec["text"]["useful_rate"].get<double>(),
               100 * rec["text"]["success_rate"].get<double>(),
               100 * rec["prior"]["useful_rate"].get<double>(),
               rec["retrieval"]["text_r1"].get<double>());
  return rec;
}

}  // namespace

json run_tables(const TablesSpec& spec, const TablesOptions& o) {
  CLASP_CHECK(!o.out_dir.empty(), "tables: no output directory");
  const auto t_all = std::chrono::steady_clock::now();
  fs::create_directories(o.out_dir);
  const fs::path out(o.out_dir);
  const sim::Dataset train = ensure_dataset((out / "data/train").string(), sim::Split::kTrain, spec.train, o.reuse);
  const sim::Dataset unseen = ensure_dataset((out / "data/unseen").string(), sim::Split::kUnseen, spec.unseen, o.reuse);

  json results = tables_skeleton(spec);
  GenerationOptions go;
  go.episodes = spec.generation_episodes;
  go.horizon = spec.horizon;
  go.split = "unseen";
  bool sheets_done = false;
  auto write_results = [&] {
    results["seconds"] = seconds_since(t_all);
    std::ofstream(out / "results.json") << results.dump(1) << "\n";
    std::ofstream(out / "results.md") << tables_markdown(results);
  };
  // Baselines first: they need no training, and the tables can then be written after every run.
  results["baselines"] = baseline_generations(spec, go);
  RunContext context{train, unseen, o, out, go, sheets_done};
  for (const auto& run : spec.runs) {
    json rj = {{"name", run.name},
               {"config", fs::path(run.config).filename().string()},
               {"betas", {run.beta_align, run.beta_caption, run.beta_policy}},
               {"per_seed", json::array()}};
    results["runs"].push_back(rj);  // filled seed by seed; the tables skip runs still empty
    for (uint64_t seed : run.seeds.empty() ? spec.seeds : run.seeds) {
      results["runs"].back()["per_seed"].push_back(evaluate_run_seed(spec, run, seed, context));
      write_results();
    }
  }
  write_results();
  return results;
}

namespace {

// Mean +- sd in percent of a per-seed field (a JSON pointer into each per-seed record).
std::string cell(const json& per_seed, const std::string& pointer, double scale = 100) {
  std::vector<double> v;
  for (const auto& r : per_seed) v.push_back(r.at(json::json_pointer(pointer)).get<double>() * scale);
  const json s = stats_of(v);
  char buf[64];
  if (v.size() > 1)
    std::snprintf(buf, sizeof buf, "%.1f ± %.1f", s["mean"].get<double>(), s["sd"].get<double>());
  else
    std::snprintf(buf, sizeof buf, "%.1f", s["mean"].get<double>());
  return buf;
}

std::string paper(const std::string& name, const char* dist, const char* det, const char* s2s) {
  if (name == "distributional") return dist;
  if (name == "deterministic") return det;
  if (name == "seq2seq") return s2s;
  return "-";
}

}  // namespace

namespace {

// The runs with a measured seed (the tables skip runs still empty).
json measured_runs(const json& r) {
  json runs = json::array();
  for (const auto& run : r["runs"])
    if (!run["per_seed"].empty()) runs.push_back(run);
  return runs;
}

void retrieval_table(std::ostream& md, const json& sp, const json& runs) {
  md << "### Table I: retrieval on unseen (gallery " << sp["gallery"] << ", " << sp["galleries"]
     << " galleries, ip, strict)\n\n"
     << "| run | betas (align, caption, policy) | n | text R@1 | text R@5 | behaviour R@1 | behaviour R@5 |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const auto& run : runs) {
    if (run["betas"][0].get<double>() == 0) continue;  // no aligned space: no retrieval
    const auto& p = run["per_seed"];
    md << "| " << run["name"].get<std::string>() << " | " << run["betas"].dump() << " | " << p.size()
       << " | " << cell(p, "/retrieval/text_r1", 1) << " | " << cell(p, "/retrieval/text_r5", 1)
       << " | " << cell(p, "/retrieval/behaviour_r1", 1) << " | "
       << cell(p, "/retrieval/behaviour_r5", 1) << " |\n";
  }
}

void caption_table(std::ostream& md, const json& sp, const json& runs) {
  md << "\n### Table II: caption accuracy on unseen behaviours (beam " << sp["beam"] << ")\n\n"
     << "| run | n | accuracy (exact label) | describes the behaviour | paper | well-formed | family | "
        "pushed block | target |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& run : runs) {
    const auto& p = run["per_seed"];
    const std::string name = run["name"];
    md << "| " << name << " | " << p.size() << " | " << cell(p, "/caption/accuracy") << " | "
       << cell(p, "/caption/describes") << " | " << paper(name, "46.6", "40.0", "26.6") << " | "
       << cell(p, "/caption/well_formed") << " | " << cell(p, "/caption/family") << " | "
       << cell(p, "/caption/block") << " | " << cell(p, "/caption/target") << " |\n";
  }
  if (!runs.empty()) {
    char chance[32];  // the same episodes in every run: one figure
    std::snprintf(chance, sizeof chance, "%.2f",
                  100 * runs.front()["per_seed"][0]["caption"]["chance_describes"].get<double>());
    md << "\n\"Describes the behaviour\": the caption's command, posed at the episode's first "
          "state, is achieved at its last by Language-Table's success oracle "
          "(sim::label_describes; the paper judged by watching the behaviour). A uniformly random "
          "label scores "
       << chance << " % on it.\n";
  }
}

void generation_table(std::ostream& md, const json& sp, const json& runs, const json& base) {
  md << "\n### Table III: useful trajectories on unseen layouts (" << sp["generation_episodes"]
     << " episodes per cell and seed, horizon " << sp["horizon"] << ")\n\n"
     << "| mode | run | n | useful | paper useful | task success |\n|---|---|---|---|---|---|\n";
  md << "| random exploration | - | " << base["random"].size() << " | "
     << cell(base["random"], "/useful_rate") << " | 27.7 | " << cell(base["random"], "/success_rate")
     << " |\n";
  for (const char* mode : {"text", "prior"})
    for (const auto& run : runs) {
      const auto& p = run["per_seed"];
      const std::string name = run["name"];
      md << "| " << (std::string(mode) == "text" ? "text-conditioned" : "behaviour prior") << " | "
         << name << " | " << p.size() << " | " << cell(p, std::string("/") + mode + "/useful_rate")
         << " | "
         << (name == "distributional" ? (std::string(mode) == "text" ? "60.0" : "87.7") : "-")
         << " | " << cell(p, std::string("/") + mode + "/success_rate") << " |\n";
    }
  md << "| scripted demonstrator | - | " << base["demonstrator"].size() << " | "
     << cell(base["demonstrator"], "/useful_rate") << " | - | "
     << cell(base["demonstrator"], "/success_rate") << " |\n";
}

void family_table(std::ostream& md, const json& runs, const json& base) {
  md << "\nText-conditioned task success by family (mean ± sd over seeds):\n\n| run |";
  std::vector<std::string> fams;
  for (int f = 0; f < sim::kNumTaskFamilies; ++f)
    fams.emplace_back(sim::family_name(static_cast<sim::TaskFamily>(f)));
  for (const auto& f : fams) md << " " << f << " |";
  md << "\n|---|";
  for (size_t f = 0; f < fams.size(); ++f) md << "---|";
  md << "\n";
  for (const auto& run : runs) {
    md << "| " << run["name"].get<std::string>() << " |";
    for (const auto& f : fams) md << " " << cell(run["per_seed"], "/text/by_family/" + f + "/success_rate") << " |";
    md << "\n";
  }
  for (const char* b : {"random", "demonstrator"}) {
    md << "| " << b << " |";
    for (const auto& f : fams) md << " " << cell(base[b], "/by_family/" + f + "/success_rate") << " |";
    md << "\n";
  }
}

}  // namespace

std::string tables_markdown(const json& r) {
  std::ostringstream md;
  const json& sp = r["spec"];
  md << "Unseen split: " << sp["unseen"]["episodes"] << " episodes (seed " << sp["unseen"]["seed"]
     << "); training: " << sp["train"]["episodes"] << " train-split episodes (seed "
     << sp["train"]["seed"] << "), " << sp["epochs"] << " epochs. Cells: mean ± sample sd over "
     << "training seeds (n per row). Whole run: " << static_cast<int>(r.value("seconds", 0.0))
     << " s.\n\n";
  const json runs = measured_runs(r);
  retrieval_table(md, sp, runs);
  caption_table(md, sp, runs);
  generation_table(md, sp, runs, r["baselines"]);
  family_table(md, runs, r["baselines"]);
  return md.str();
}

}  // namespace clasp::experiments
