// clasp-eval retrieval --model MODEL --data DIR [--gallery N] [--galleries G] [--score NAME]
//                      [--seed S] [--json]
// Zero-shot retrieval, both directions, R@1/5/10 strict and semantic, R@1 by unseen subgroup and
// by task family (models/eval/retrieval.h).
// --gallery 0 means the whole split. With --json, one JSON object on stdout.
// clasp-eval probe --model MODEL --reference DIR [--references N] --data DIR [--k K] [--json]
// k-NN probe of the label fields each tower's embedding carries, by unseen subgroup
// (models/eval/field_probe.h); the references are the first N episodes of DIR (a train split).
// clasp-eval caption | generate | all | ablations ...   (built with the heads, CLASP_MODELS_AUX: the same
// subcommands as clasp-eval-aux, forwarded to models/caption/aux_cli.h)
// clasp-eval sigma --model MODEL --data DIR [--samples S] [--seed S] [--json]
// The distributional heads' sigmas per tower and what one sample moves the CLIP logits by
// (models/eval/sigma_stats.h).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#ifdef CLASP_EVAL_WITH_AUX
#include "models/caption/aux_cli.h"
#endif
#include "models/eval/field_probe.h"
#include "models/eval/retrieval.h"
#include "models/eval/sigma_stats.h"

int main(int argc, char** argv) {
#ifdef CLASP_EVAL_WITH_AUX
  // Built with the heads: their evaluations run from here too (the interface).
  if (argc > 1 && clasp::caption::is_forwarded_eval_command(argv[1]))
    return clasp::caption::run_aux_cli(argc, argv, "clasp-eval");
#endif
  CLI::App app{"clasp-eval: evaluate a CLASP model"};
  app.require_subcommand(1);
#ifdef CLASP_EVAL_WITH_AUX
  // Listed for --help only: main forwards them before parsing (options: clasp-eval NAME --help).
  for (const auto& c : clasp::caption::forwarded_eval_commands()) app.add_subcommand(c.name, c.description);
#endif
  auto* ret = app.add_subcommand("retrieval", "text <-> behaviour retrieval R@k");
  std::string model_path, data_dir, score = "ip";
  int gallery = 15, galleries = 200;
  uint64_t seed = 1;
  bool json = false;
  ret->add_option("--model", model_path, "model file")->required();
  ret->add_option("--data", data_dir, "dataset directory (e.g. the unseen split)")->required();
  ret->add_option("--gallery", gallery, "gallery size (0 = whole split)");
  ret->add_option("--galleries", galleries, "random galleries to average");
  ret->add_option("--score", score, "ip | csd | sample");
  ret->add_option("--seed", seed, "gallery / sample seed");
  ret->add_flag("--json", json, "print one JSON object on stdout");
  auto* probe = app.add_subcommand("probe", "k-NN probe of the label fields in each embedding");
  std::string reference_dir;
  int references = 5000, k = 10;
  probe->add_option("--model", model_path, "model file")->required();
  probe->add_option("--reference", reference_dir, "labelled reference episodes (a train split)")
      ->required();
  probe->add_option("--references", references, "use the first N reference episodes")
      ->check(CLI::Range(1, 1 << 30));
  probe->add_option("--data", data_dir, "episodes to classify (e.g. the unseen split)")->required();
  probe->add_option("--k", k, "neighbours")->check(CLI::Range(1, 1000));
  probe->add_flag("--json", json, "print one JSON object on stdout");
  auto* sig = app.add_subcommand("sigma", "sigma statistics and the logit noise of one sample");
  int samples = 20;
  sig->add_option("--model", model_path, "model file")->required();
  sig->add_option("--data", data_dir, "dataset directory (e.g. the unseen split)")->required();
  sig->add_option("--samples", samples, "samples per item for the logit noise")
      ->check(CLI::Range(1, 10000));
  sig->add_option("--seed", seed, "sample seed");
  sig->add_flag("--json", json, "print one JSON object on stdout");
  CLI11_PARSE(app, argc, argv);
  try {
    using namespace clasp::models;
    const ClaspModel model = ClaspModel::load(model_path);
    const auto data = clasp::sim::load_dataset(data_dir);
    if (*probe) {
      auto ref = clasp::sim::load_dataset(reference_dir);
      if (ref.episodes.size() > static_cast<size_t>(references)) ref.episodes.resize(references);
      const FieldProbe p = probe_fields(embed_split(model, ref), embed_split(model, data), k);
      if (json) {
        std::printf("%s\n", p.to_json().dump().c_str());
        return 0;
      }
      std::printf("%s: k-NN (k %d) over %d reference episodes, top vote right (%%)\n",
                  model_path.c_str(), p.k, p.references);
      for (const auto& r : p.rows)
        std::printf("  %-22s %-18s %4d items  family %5.1f  block %5.1f  target %5.1f\n",
                    r.probe.c_str(), r.subgroup.c_str(), r.items, r.family, r.block, r.target);
      return 0;
    }
    if (*sig) {
      const double tau = std::exp(-static_cast<double>(model.net().log_scale().value(0, 0)));
      const SigmaStats st = sigma_stats(embed_split(model, data), tau, samples, seed);
      if (json) {
        std::printf("%s\n", st.to_json().dump().c_str());
        return 0;
      }
      std::printf("%s, %s, %d episodes, temperature %.4f\n", model_path.c_str(),
                  model.config().variant.c_str(), st.items, st.temperature);
      for (const auto& [name, t] : {std::pair{"text", &st.text}, {"behaviour", &st.behaviour}})
        std::printf("  %-9s sigma %.4f (item cv %.3f)  ||sigma|| %.3f [%.3f, %.3f]  "
                    "||sigma|| of rank-1 hits %.3f (%d) / misses %.3f (%d)\n",
                    name, t->sigma_mean, t->sigma_item_cv, t->noise_norm_mean, t->noise_norm_min,
                    t->noise_norm_max, t->noise_norm_hit, t->hits, t->noise_norm_miss, t->misses);
      std::printf("  one sample per side moves a logit by %.2f (std); median margin %.2f\n",
                  st.logit_noise_std, st.margin_median);
      return 0;
    }
    RetrievalOptions o;
    o.gallery = gallery;
    o.galleries = galleries;
    o.score = parse_score(score);
    o.seed = seed;
    const RetrievalReport r = evaluate_retrieval(embed_split(model, data), o);
    if (json) {
      nlohmann::json j = r.to_json();
      j["model"] = model_path;
      j["data"] = data_dir;
      j["variant"] = model.config().variant;
      std::printf("%s\n", j.dump().c_str());
      return 0;
    }
    auto line = [](const char* name, const RecallAtK& k) {
      std::printf("  %-28s R@1 %5.1f  R@5 %5.1f  R@10 %5.1f\n", name, k.r1, k.r5, k.r10);
    };
    std::printf("%s, %s, score %s, gallery %d x %d, %d episodes\n", model_path.c_str(),
                model.config().variant.c_str(), r.score.c_str(), r.gallery, r.galleries, r.items);
    line("text->behaviour strict", r.text_to_behaviour_strict);
    line("text->behaviour semantic", r.text_to_behaviour_semantic);
    line("behaviour->text strict", r.behaviour_to_text_strict);
    line("behaviour->text semantic", r.behaviour_to_text_semantic);
    auto fields = [](const char* name, const FieldAgreement& f) {
      std::printf("  %-28s family %5.1f  block %5.1f  target %5.1f\n", name, f.family, f.block,
                  f.target);
    };
    std::printf("  top-1 label fields that agree with the query's (%%):\n");
    fields("text->behaviour", r.text_to_behaviour_fields);
    fields("behaviour->text", r.behaviour_to_text_fields);
    auto groups = [](const char* title, const std::vector<GroupRecall>& gs) {
      std::printf("  R@1 by %s (strict / semantic):\n", title);
      for (const auto& g : gs)
        std::printf("  %-30s %4d items  text->beh %5.1f / %5.1f  beh->text %5.1f / %5.1f\n",
                    g.name.c_str(), g.items, g.text_to_behaviour_strict,
                    g.text_to_behaviour_semantic, g.behaviour_to_text_strict,
                    g.behaviour_to_text_semantic);
    };
    auto misses = [](const char* name, const std::vector<std::pair<std::string, int>>& m) {
      std::printf("  strict misses at R@5, %s, by label (queries over all galleries):", name);
      for (const auto& [key, n] : m) std::printf(" %s x%d;", key.c_str(), n);
      std::printf("%s\n", m.empty() ? " none" : "");
    };
    misses("text->behaviour", r.text_to_behaviour_r5_misses);
    misses("behaviour->text", r.behaviour_to_text_r5_misses);
    groups("unseen subgroup", r.by_subgroup);
    groups("task family", r.by_family);
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
