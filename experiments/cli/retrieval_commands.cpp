// clasp-eval retrieval --model MODEL --data DIR [--gallery N] [--galleries G] [--score ip|csd|sample]
//                      [--seed S] [--json]
//   Zero-shot retrieval, both directions, R@1/5/10 strict and semantic, R@1 by unseen subgroup and
//   by task family (models/eval/retrieval.h); --gallery 0 means the whole split.
// clasp-eval probe --model MODEL --reference DIR [--references N] --data DIR [--k K] [--json]
//   k-NN probe of the label fields each tower's embedding carries, by unseen subgroup
//   (models/eval/field_probe.h); the references are the first N episodes of DIR (a train split).
// clasp-eval sigma --model MODEL --data DIR [--samples S] [--seed S] [--json]
//   The distributional heads' sigmas per tower and what one sample moves the CLIP logits by
//   (models/eval/sigma_stats.h).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "experiments/cli/commands.h"
#include "models/eval/field_probe.h"
#include "models/eval/retrieval.h"
#include "models/eval/sigma_stats.h"

namespace clasp::experiments {
namespace {

using namespace clasp::models;

struct RetrievalArgs {
  std::string model, data, score = "ip";
  int gallery = 15, galleries = 200;
  uint64_t seed = 1;
  bool json = false;
};

void print_retrieval(const RetrievalArgs& a, const ClaspModel& model, const RetrievalReport& r) {
  auto line = [](const char* name, const RecallAtK& k) {
    std::printf("  %-28s R@1 %5.1f  R@5 %5.1f  R@10 %5.1f\n", name, k.r1, k.r5, k.r10);
  };
  std::printf("%s, %s, score %s, gallery %d x %d, %d episodes\n", a.model.c_str(),
              model.config().variant.c_str(), r.score.c_str(), r.gallery, r.galleries, r.items);
  line("text->behaviour strict", r.text_to_behaviour_strict);
  line("text->behaviour semantic", r.text_to_behaviour_semantic);
  line("behaviour->text strict", r.behaviour_to_text_strict);
  line("behaviour->text semantic", r.behaviour_to_text_semantic);
  auto fields = [](const char* name, const FieldAgreement& f) {
    std::printf("  %-28s family %5.1f  block %5.1f  target %5.1f\n", name, f.family, f.block, f.target);
  };
  std::printf("  top-1 label fields that agree with the query's (%%):\n");
  fields("text->behaviour", r.text_to_behaviour_fields);
  fields("behaviour->text", r.behaviour_to_text_fields);
  auto misses = [](const char* name, const std::vector<std::pair<std::string, int>>& m) {
    std::printf("  strict misses at R@5, %s, by label (queries over all galleries):", name);
    for (const auto& [key, n] : m) std::printf(" %s x%d;", key.c_str(), n);
    std::printf("%s\n", m.empty() ? " none" : "");
  };
  misses("text->behaviour", r.text_to_behaviour_r5_misses);
  misses("behaviour->text", r.behaviour_to_text_r5_misses);
  auto groups = [](const char* title, const std::vector<GroupRecall>& gs) {
    std::printf("  R@1 by %s (strict / semantic):\n", title);
    for (const auto& g : gs)
      std::printf("  %-30s %4d items  text->beh %5.1f / %5.1f  beh->text %5.1f / %5.1f\n", g.name.c_str(),
                  g.items, g.text_to_behaviour_strict, g.text_to_behaviour_semantic,
                  g.behaviour_to_text_strict, g.behaviour_to_text_semantic);
  };
  groups("unseen subgroup", r.by_subgroup);
  groups("task family", r.by_family);
}

void run_retrieval(const RetrievalArgs& a) {
  const ClaspModel model = ClaspModel::load(a.model);
  RetrievalOptions o;
  o.gallery = a.gallery;
  o.galleries = a.galleries;
  o.score = parse_score(a.score);
  o.seed = a.seed;
  const RetrievalReport r = evaluate_retrieval(embed_split(model, sim::load_dataset(a.data)), o);
  if (!a.json) return print_retrieval(a, model, r);
  nlohmann::json j = r.to_json();
  j["model"] = a.model;
  j["data"] = a.data;
  j["variant"] = model.config().variant;
  std::printf("%s\n", j.dump().c_str());
}

void add_retrieval(CLI::App& app) {
  auto a = std::make_shared<RetrievalArgs>();
  auto* c = app.add_subcommand("retrieval", "text <-> behaviour retrieval R@k (Table I)");
  c->add_option("--model", a->model, "model file")->required();
  c->add_option("--data", a->data, "dataset directory (e.g. the unseen split)")->required();
  c->add_option("--gallery", a->gallery, "gallery size (0 = whole split)");
  c->add_option("--galleries", a->galleries, "random galleries to average");
  c->add_option("--score", a->score, "ip | csd | sample");
  c->add_option("--seed", a->seed, "gallery / sample seed");
  c->add_flag("--json", a->json, "print one JSON object on stdout");
  c->callback([a] { run_retrieval(*a); });
}

struct ProbeArgs {
  std::string model, reference, data;
  int references = 5000, k = 10;
  bool json = false;
};

void run_probe(const ProbeArgs& a) {
  const ClaspModel model = ClaspModel::load(a.model);
  auto ref = sim::load_dataset(a.reference);
  if (ref.episodes.size() > static_cast<size_t>(a.references)) ref.episodes.resize(a.references);
  const FieldProbe p = probe_fields(embed_split(model, ref), embed_split(model, sim::load_dataset(a.data)), a.k);
  if (a.json) {
    std::printf("%s\n", p.to_json().dump().c_str());
    return;
  }
  std::printf("%s: k-NN (k %d) over %d reference episodes, top vote right (%%)\n", a.model.c_str(), p.k,
              p.references);
  for (const auto& r : p.rows)
    std::printf("  %-22s %-18s %4d items  family %5.1f  block %5.1f  target %5.1f\n", r.probe.c_str(),
                r.subgroup.c_str(), r.items, r.family, r.block, r.target);
}

void add_probe(CLI::App& app) {
  auto a = std::make_shared<ProbeArgs>();
  auto* c = app.add_subcommand("probe", "k-NN probe of the label fields in each embedding");
  c->add_option("--model", a->model, "model file")->required();
  c->add_option("--reference", a->reference, "labelled reference episodes (a train split)")->required();
  c->add_option("--references", a->references, "use the first N reference episodes")->check(CLI::Range(1, 1 << 30));
  c->add_option("--data", a->data, "episodes to classify (e.g. the unseen split)")->required();
  c->add_option("--k", a->k, "neighbours")->check(CLI::Range(1, 1000));
  c->add_flag("--json", a->json, "print one JSON object on stdout");
  c->callback([a] { run_probe(*a); });
}

struct SigmaArgs {
  std::string model, data;
  int samples = 20;
  uint64_t seed = 1;
  bool json = false;
};

void run_sigma(const SigmaArgs& a) {
  const ClaspModel model = ClaspModel::load(a.model);
  const double tau = std::exp(-static_cast<double>(model.net().log_scale().value(0, 0)));
  const SigmaStats st = sigma_stats(embed_split(model, sim::load_dataset(a.data)), tau, a.samples, a.seed);
  if (a.json) {
    std::printf("%s\n", st.to_json().dump().c_str());
    return;
  }
  std::printf("%s, %s, %d episodes, temperature %.4f\n", a.model.c_str(), model.config().variant.c_str(),
              st.items, st.temperature);
  for (const auto& [name, t] : {std::pair{"text", &st.text}, {"behaviour", &st.behaviour}})
    std::printf("  %-9s sigma %.4f (item cv %.3f)  ||sigma|| %.3f [%.3f, %.3f]  "
                "||sigma|| of rank-1 hits %.3f (%d) / misses %.3f (%d)\n",
                name, t->sigma_mean, t->sigma_item_cv, t->noise_norm_mean, t->noise_norm_min,
                t->noise_norm_max, t->noise_norm_hit, t->hits, t->noise_norm_miss, t->misses);
  std::printf("  one sample per side moves a logit by %.2f (std); median margin %.2f\n", st.logit_noise_std,
              st.margin_median);
}

void add_sigma(CLI::App& app) {
  auto a = std::make_shared<SigmaArgs>();
  auto* c = app.add_subcommand("sigma", "sigma statistics and the logit noise of one sample");
  c->add_option("--model", a->model, "model file")->required();
  c->add_option("--data", a->data, "dataset directory (e.g. the unseen split)")->required();
  c->add_option("--samples", a->samples, "samples per item for the logit noise")->check(CLI::Range(1, 10000));
  c->add_option("--seed", a->seed, "sample seed");
  c->add_flag("--json", a->json, "print one JSON object on stdout");
  c->callback([a] { run_sigma(*a); });
}

}  // namespace

void add_retrieval_commands(CLI::App& app) {
  add_retrieval(app);
  add_probe(app);
  add_sigma(app);
}

}  // namespace clasp::experiments
