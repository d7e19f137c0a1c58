// clasp-eval generate [--model M [--heads HEADS]] --mode random|text|prior|demonstrator
//                     [--episodes N] [--split unseen|train] [--seed S] [--horizon H] [--json]
//                     [--stop auto|none|done|oracle|still] [--stop-threshold P] [--stop-patience K]
//                     [--stop-hold 0|1] [--stop-action A] [--stop-align C]
//                     [--temperature T] [--normalise 0|1] [--resample N] [--reject-done 0|1]
//                     [--min-action A] [--reach-steps K [--reach-distance M]] [--prior-horizon H]
//                     [--sheet PNG [--sheet-examples N]] [--trace JSONL]
//   Table III's measure: useful trajectories and task success of generated behaviours.
// clasp-eval imitate --model M [--heads HEADS] --data DIR [--json]
//   The policy's open-loop imitation error (and the done head's accuracy) on demonstrations.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <spdlog/spdlog.h>

#include "experiments/caption_eval.h"
#include "experiments/cli/commands.h"
#include "experiments/contact_sheets.h"
#include "experiments/generation_eval.h"
#include "experiments/imitation_eval.h"
#include "sim/tasks.h"

namespace clasp::experiments {
namespace {

struct GenerateArgs {
  std::string model, heads, mode = "text", stop = "auto", sheet, trace;
  int sheet_examples = 8;
  bool json = false;
  GenerationOptions options;
};

// --trace: one JSON line per episode; with a model, the grammar phrasing nearest to the followed
// z, its cosine, and whether that command's task already holds at s_0.
nlohmann::json trace_json(const GenerationTrace& t, const PhrasingIndex* index) {
  nlohmann::json j = {{"index", t.index}, {"instruction", t.instruction},
                      {"family", sim::family_name(t.label.family)}, {"useful", t.useful},
                      {"success", t.success}, {"moved", t.moved}, {"pushed_off", t.pushed_off},
                      {"steps", t.steps}, {"stopped_at", t.stopped_at}, {"samples", t.samples},
                      {"done_p0", t.done_p0}, {"action0", t.action0}, {"mean_action", t.mean_action},
                      {"raw_norm", t.raw_norm}, {"reach", t.reach}, {"done_max", t.done_max},
                      {"useful_step", t.useful_step}, {"off_step", t.off_step}, {"align_end", t.align_end}};
  if (!index || t.z.empty()) return j;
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
  return j;
}

void write_traces(const std::string& path, const models::ClaspModel* model,
                  const std::vector<GenerationTrace>& traces) {
  std::ofstream out(path);
  CLASP_CHECK_CODE(out.good(), ErrorCode::kIo, "cannot write ", path);
  std::optional<PhrasingIndex> index;
  if (model) index = PhrasingIndex::build(*model);
  for (const auto& t : traces) out << trace_json(t, index ? &*index : nullptr).dump() << "\n";
  spdlog::info("wrote {} traces to {}", traces.size(), path);
}

void print_generation(const GenerateArgs& a, const GenerationEval& ev) {
  if (a.json) {
    auto j = ev.to_json();
    j["mode"] = a.mode;
    std::cout << j.dump() << "\n";
    return;
  }
  const double n = ev.episodes;
  std::printf("%s: useful %.1f%%  success %.1f%%  (at the end %.1f%%; pushed off %.1f%%, nothing moved %.1f%%; "
              "stopped %.1f%%, mean %.1f steps; %d episodes, horizon %d)\n",
              a.mode.c_str(), 100 * ev.useful_rate(), 100 * ev.success_rate(), 100 * ev.final_success / n,
              100 * ev.pushed_off / n, 100 * ev.still / n, 100 * ev.stopped / n, ev.steps / n, ev.episodes,
              a.options.horizon);
}

void run_generate(const GenerateArgs& a) {
  GenerationOptions o = a.options;
  o.mode = parse_generation_mode(a.mode);
  o.stop = parse_stop_mode(a.stop);
  std::optional<models::ClaspModel> model;
  std::optional<heads::Heads> heads;
  if (!a.model.empty()) model = models::ClaspModel::load(a.model);
  if (!a.heads.empty() || (!a.model.empty() && heads::Heads::bundled(a.model))) heads = load_heads(a.model, a.heads);
  GenerationSheet sheet(a.sheet.empty() ? 0 : a.sheet_examples);
  o.on_episode = sheet.recorder();
  std::vector<GenerationTrace> traces;
  if (!a.trace.empty()) o.traces = &traces;
  const auto ev = evaluate_generation(model ? &*model : nullptr, heads ? &*heads : nullptr, o);
  if (!a.sheet.empty())
    sheet.write(a.mode + " generation, " + o.split + " split, seed " + std::to_string(o.seed) + " (start | end)",
                a.sheet);
  if (!a.trace.empty()) write_traces(a.trace, model ? &*model : nullptr, traces);
  print_generation(a, ev);
}

// When a generated behaviour ends (the stop rule's overrides of the heads' "done" section).
void add_stop_options(CLI::App* c, GenerateArgs& a) {
  auto& o = a.options;
  c->add_option("--stop", a.stop,
                "when a behaviour ends: auto (the done head if the policy has one), none (the horizon), done, "
                "oracle (the task's predicate: a diagnostic), still (the policy's action norm)")
      ->check(CLI::IsMember({"auto", "none", "done", "oracle", "still"}));
  c->add_option("--stop-action", o.stop_still_action, "--stop still: normalised action norm that counts as still")
      ->check(CLI::Range(1e-6, 10.0));
  c->add_option("--stop-threshold", o.stop_threshold, "p(done) that holds still (default: the heads')")
      ->check(CLI::Range(1e-6, 1 - 1e-6));
  c->add_option("--stop-patience", o.stop_patience, "firing steps in a row that end it (default: the heads')")
      ->check(CLI::Range(1, 1000));
  c->add_option("--stop-hold", o.stop_hold, "1: hold still while the head fires, 0: act on (default: the heads')")
      ->check(CLI::Range(0, 1));
  c->add_option("--stop-align", o.stop_align,
                "a stop also needs cos(z_b of the behaviour so far, z) >= this; 0 = off (default: the heads' done.align)")
      ->check(CLI::Range(0.0, 0.999));
}

// How prior mode draws its commands (overrides of the heads' "prior" section).
void add_prior_options(CLI::App* c, GenerationOptions& o) {
  c->add_option("--normalise", o.prior_normalise, "prior mode: 1 scales samples to unit length (default: the heads')")
      ->check(CLI::Range(0, 1));
  c->add_option("--temperature", o.prior_temperature, "prior mode: base-Gaussian scale (default: the heads')")
      ->check(CLI::Range(1e-6, 100.0));
  c->add_option("--resample", o.prior_resample, "prior mode: draws at most per command (default: the heads')")
      ->check(CLI::Range(1, 1000));
  c->add_option("--reject-done", o.prior_reject_done,
                "prior mode: 1 redraws samples the done head calls done at s_0 (default: the heads')")
      ->check(CLI::Range(0, 1));
  c->add_option("--min-action", o.prior_min_action,
                "prior mode: redraw while |pi(z, s_0)| is below this (default: the heads')")
      ->check(CLI::Range(0.0, 10.0));
  c->add_option("--reach-steps", o.prior_reach_steps,
                "prior mode: redraw unless the policy, imagined on the effector alone for this many steps, "
                "comes near a block (default: the heads')")
      ->check(CLI::Range(0, 1000));
  c->add_option("--reach-distance", o.prior_reach_distance, "prior mode: that distance, m (default: the heads')")
      ->check(CLI::Range(1e-4, 1.0));
  c->add_option("--prior-horizon", o.prior_horizon,
                "prior mode: control steps per behaviour, 0 = --horizon (default: the heads' prior.horizon)")
      ->check(CLI::Range(0, 100000));
}

void add_generate(CLI::App& app) {
  auto a = std::make_shared<GenerateArgs>();
  auto& o = a->options;
  auto* c = app.add_subcommand("generate", "useful-trajectory and success rates (Table III)");
  c->add_option("--model", a->model, "model file (text and prior modes)");
  c->add_option("--heads", a->heads, "heads file (default: the heads bundled in --model)");
  c->add_option("--mode", a->mode)->check(CLI::IsMember({"random", "text", "prior", "demonstrator"}));
  c->add_option("--episodes", o.episodes)->check(CLI::Range(1, 100000));
  c->add_option("--split", o.split)->check(CLI::IsMember({"train", "unseen"}));
  c->add_option("--seed", o.seed);
  c->add_option("--horizon", o.horizon)->check(CLI::Range(1, 2000));
  c->add_flag("--json", a->json);
  add_stop_options(c, *a);
  add_prior_options(c, o);
  c->add_option("--sheet", a->sheet, "contact sheet PNG of the first episodes (start | end)");
  c->add_option("--sheet-examples", a->sheet_examples)->check(CLI::Range(1, 64));
  c->add_option("--trace", a->trace,
                "JSON lines, one per episode: outcome, p(done) and |action| at s_0, the nearest grammar "
                "phrasing to z (text/prior modes)");
  c->callback([a] { run_generate(*a); });
}

void add_imitate(CLI::App& app) {
  struct Args {
    std::string model, heads, data;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("imitate", "the policy's imitation MSE on demonstrations");
  c->add_option("--model", a->model, "model file")->required();
  c->add_option("--heads", a->heads, "heads file (default: the heads bundled in --model)");
  c->add_option("--data", a->data, "demonstrations (held out: the unseen split)")->required();
  c->add_flag("--json", a->json);
  c->callback([a] {
    const auto model = models::ClaspModel::load(a->model);
    const auto ev = evaluate_imitation(model, load_heads(a->model, a->heads), sim::load_dataset(a->data));
    if (a->json) {
      std::cout << ev.to_json().dump() << "\n";
      return;
    }
    std::printf("policy imitation MSE %.4f (zero action %.4f) over %ld pairs of %d episodes\n", ev.mse,
                ev.zero_mse, ev.pairs, ev.episodes);
    if (ev.has_done)
      std::printf("done head: accuracy %.1f%% (done states %.1f%%), recall %.1f%%, precision %.1f%%, BCE %.4f\n",
                  100 * ev.done_accuracy, 100 * ev.done_share, 100 * ev.done_recall, 100 * ev.done_precision,
                  ev.done_bce);
  });
}

}  // namespace

void add_generation_commands(CLI::App& app) {
  add_generate(app);
  add_imitate(app);
}

}  // namespace clasp::experiments
