// clasp-eval caption --model M [--heads HEADS] --data DIR [--beam N] [--max-length L] [--json]
//                    [--retrieve]                 (nearest grammar phrasing in the aligned space)
//                    [--rerank W | --decoded]     (the n-best re-ranked in the aligned space | the
//                                                  beam's own best; default: the heads' "caption")
//                    [--well-formed-first 0|1]    (re-ranked: grammar instructions first)
//                    [--project T] [--retrieved M] [--length-penalty A]
//                    [--sheet PNG [--sheet-examples N]] [--examples N]
//   Table II's measure: the exact label, each field, well-formed, and "describes" (the caption's
//   command achieved by the behaviour, sim::label_describes).
// clasp-eval label-probe --model M --train DIR --data DIR [--k K] [--json]
//   The label fields a k-NN reads off the behaviour embeddings (the captioner's ceiling on them).
// clasp-eval oracle --train DIR --data DIR [--config HEADS.json] [--beam N] [--json]
//   The captioner's ceiling with a perfect encoder.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <spdlog/spdlog.h>

#include "experiments/caption_eval.h"
#include "experiments/cli/commands.h"
#include "experiments/contact_sheets.h"

namespace clasp::experiments {
namespace {

struct CaptionArgs {
  std::string model, heads, data, sheet;
  int beam = 5, max_length = 24, sheet_examples = 8, examples = 20, retrieved = 0;
  int well_formed_first = -1;  // -1: as the heads' "caption" section
  double rerank = -1, length_penalty = 1, project = 0;
  bool decoded = false, retrieve = false, json = false;
};

// How the run decoded, for the one-line report.
std::string decoding_summary(const CaptionArgs& a, const CaptionOptions& o) {
  if (a.retrieve) return "retrieval";
  std::string s = "beam " + std::to_string(a.beam);
  if (o.rerank_lm_weight) s += ", re-ranked, LM weight " + std::to_string(*o.rerank_lm_weight);
  if (o.well_formed_first) s += ", well-formed first";
  if (a.length_penalty != 1) s += ", alpha " + std::to_string(a.length_penalty);
  if (a.project > 0) s += ", projected, T " + std::to_string(a.project);
  if (a.retrieved > 0) s += ", " + std::to_string(a.retrieved) + " retrieved";
  return s;
}

// The decoding options: the daemon's order (the heads' "caption" section) unless told otherwise.
CaptionOptions caption_options(const CaptionArgs& a, const heads::Heads& h) {
  CaptionOptions o;
  o.beam = a.beam;
  o.max_length = a.max_length;
  o.length_penalty = a.length_penalty;
  double rerank = a.rerank;
  if (rerank < 0 && !a.decoded && h.config.caption.enabled) rerank = h.config.caption.lm_weight;
  if (rerank >= 0) o.rerank_lm_weight = rerank;
  o.well_formed_first = a.well_formed_first < 0 ? rerank >= 0 && h.config.caption.well_formed_first
                                                : a.well_formed_first == 1;
  o.project_temperature = a.project;
  o.retrieved = a.retrieved;
  return o;
}

void run_caption(const CaptionArgs& a) {
  const auto model = models::ClaspModel::load(a.model);
  const auto data = sim::load_dataset(a.data);
  CaptionEval ev;
  CaptionOptions o;
  if (a.retrieve) {
    ev = retrieve_captions(model, data);
  } else {
    const auto h = load_heads(a.model, a.heads);
    o = caption_options(a, h);
    ev = evaluate_captions(model, h, data, o);
  }
  if (!a.sheet.empty()) {
    caption_sheet(ev, data, a.sheet_examples, "captions: " + a.model + " on " + a.data, a.sheet);
    if (!a.json) spdlog::info("wrote {}", a.sheet);  // stdout stays JSON
  }
  if (a.json) {
    std::cout << ev.to_json(static_cast<size_t>(a.examples)).dump() << "\n";
    return;
  }
  std::printf("caption accuracy %.1f%%  well-formed %.1f%%  family %.1f%%  block %.1f%%  target %.1f%%  "
              "describes the behaviour %.1f%% (chance %.2f%%)  (%d episodes, %s)\n",
              100 * ev.accuracy(), 100 * ev.well_formed_share(), 100 * ev.share(ev.family),
              100 * ev.share(ev.block), 100 * ev.share(ev.target), 100 * ev.share(ev.describes),
              100 * ev.chance_describes_share(), ev.episodes, decoding_summary(a, o).c_str());
}

void add_caption(CLI::App& app) {
  auto a = std::make_shared<CaptionArgs>();
  auto* c = app.add_subcommand("caption", "caption accuracy (Table II)");
  c->add_option("--model", a->model, "model file")->required();
  c->add_option("--heads", a->heads, "heads file (default: the heads bundled in --model)");
  c->add_option("--data", a->data, "dataset to caption (the unseen split)")->required();
  c->add_option("--beam", a->beam, "beam width")->check(CLI::Range(1, 64));
  c->add_option("--max-length", a->max_length)->check(CLI::Range(1, 64));
  c->add_flag("--json", a->json);
  c->add_option("--rerank", a->rerank,
                "re-rank the beam's n-best by cos(z_b, text embedding) + W x mean token log-prob "
                "(default: as the heads' \"caption\" section, the daemon's order)")
      ->check(CLI::Range(0.0, 100.0));
  c->add_option("--length-penalty", a->length_penalty, "alpha of the beam's score log_prob / length^alpha")
      ->check(CLI::Range(0.0, 4.0));
  c->add_flag("--decoded", a->decoded, "the beam's own best, whatever the heads' \"caption\" section says")
      ->excludes("--rerank");
  c->add_option("--sheet", a->sheet, "contact sheet PNG of the first episodes (start with the truth | end with the caption)");
  c->add_option("--sheet-examples", a->sheet_examples)->check(CLI::Range(1, 64));
  c->add_option("--examples", a->examples, "per-episode verdicts in the JSON (first N episodes)")
      ->check(CLI::Range(0, 1000000));
  c->add_option("--project", a->project, "decode from z_b projected onto the grammar's text embeddings at temperature T")
      ->check(CLI::Range(1e-4, 10.0));
  c->add_option("--retrieved", a->retrieved,
                "with re-ranking: the M grammar phrasings nearest to z_b join the beam's hypotheses, scored by the decoder")
      ->check(CLI::Range(0, 1000))
      ->excludes("--decoded");
  c->add_option("--well-formed-first", a->well_formed_first,
                "1: with re-ranking, captions the grammar parses first; 0: not; default: as the heads' \"caption\" section")
      ->check(CLI::Range(0, 1))
      ->excludes("--decoded");
  c->add_flag("--retrieve", a->retrieve, "no decoder: the grammar phrasing whose text embedding is nearest to z_b");
  c->callback([a] { run_caption(*a); });
}

void add_label_probe(CLI::App& app) {
  struct Args {
    std::string model, train, data;
    int k = 10;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("label-probe", "label fields a k-NN reads off behaviour embeddings");
  c->add_option("--model", a->model, "model file")->required();
  c->add_option("--train", a->train, "labelled reference episodes")->required();
  c->add_option("--data", a->data, "episodes to classify")->required();
  c->add_option("--k", a->k, "neighbours")->check(CLI::Range(1, 1000));
  c->add_flag("--json", a->json);
  c->callback([a] {
    const auto p = probe_labels(models::ClaspModel::load(a->model), sim::load_dataset(a->train),
                                sim::load_dataset(a->data), a->k);
    if (a->json) {
      std::cout << p.to_json().dump() << "\n";
      return;
    }
    std::printf("%d-NN on z_b: label %.1f%%  family %.1f%%  block %.1f%%  target %.1f%%  (%d episodes; the "
                "most-moved block is the label's in %.1f%%)\n",
                a->k, 100 * p.label, 100 * p.family, 100 * p.block, 100 * p.target, p.episodes,
                100 * p.most_moved_block);
  });
}

void add_oracle(CLI::App& app) {
  struct Args {
    std::string train, data, config;
    int beam = 5, max_length = 24;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("oracle", "captioner ceiling: LM + mapper trained on perfect label embeddings");
  c->add_option("--train", a->train, "training episodes")->required();
  c->add_option("--data", a->data, "episodes to caption")->required();
  c->add_option("--config", a->config, "heads config JSON (LM and caption steps)");
  c->add_option("--beam", a->beam)->check(CLI::Range(1, 64));
  c->add_flag("--json", a->json);
  c->callback([a] {
    const auto ev = oracle_captions(heads::HeadsConfig::load(a->config), sim::load_dataset(a->train),
                                    sim::load_dataset(a->data), a->beam, a->max_length);
    if (a->json) {
      std::cout << ev.to_json().dump() << "\n";
      return;
    }
    std::printf("oracle embeddings: caption accuracy %.1f%%  well-formed %.1f%%  family %.1f%%  block %.1f%%  "
                "target %.1f%%  (%d episodes, beam %d)\n",
                100 * ev.accuracy(), 100 * ev.well_formed_share(), 100 * ev.share(ev.family),
                100 * ev.share(ev.block), 100 * ev.share(ev.target), ev.episodes, a->beam);
  });
}

}  // namespace

void add_caption_commands(CLI::App& app) {
  add_caption(app);
  add_label_probe(app);
  add_oracle(app);
}

}  // namespace clasp::experiments
