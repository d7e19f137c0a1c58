#include "experiments/results_page.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <spdlog/spdlog.h>

#include "common/json_config.h"
#include "experiments/results_chart.h"
#include "experiments/seed_stats.h"
#include "experiments/ablations.h"
#include "sim/episode.h"

namespace clasp::experiments {

using nlohmann::json;
namespace fs = std::filesystem;
using heads::save_bundle;


namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string fixed1(double v) { return percent_text(v); }

double mean(const std::vector<double>& v) { return seed_stats(v).mean; }

// The daemon's caption order for these heads (re-ranked in the aligned space when their
// "caption" section says so), or the beam's own best.
CaptionOptions caption_options(const ResultsSpec& spec, const ResultsSpec::CaptionRow& row,
                               const heads::Heads& heads) {
  CaptionOptions o;
  o.beam = spec.beam;
  o.max_length = spec.max_length;
  if (row.decoded || !heads.config.caption.enabled) return o;
  o.rerank_lm_weight = heads.config.caption.lm_weight;
  o.well_formed_first = row.well_formed_first.value_or(heads.config.caption.well_formed_first);
  return o;
}

// Measures the page's cells. A cell two sections share (the loss ablations' joint row is Table
// I-III's first joint seed) is measured once, and consecutive cells of one model file load it once.
class Cells {
 public:
  Cells(const ResultsSpec& spec, const sim::Dataset& unseen) : spec_(spec), unseen_(unseen) {}

  json retrieval(const std::string& model_path) {
    return once("retrieval|" + model_path, [&] {
      json j = models::evaluate_retrieval(models::embed_split(load({model_path, ""}, false).model, unseen_),
                                          spec_.retrieval)
                   .to_json();
      j["model"] = model_path;
      return j;
    });
  }

  // One model's captions of one set, in the daemon's order (or the beam's own best); `keep`, when
  // given and the cell is new, receives the per-episode verdicts (the contact sheet's).
  json captions(const ResultsSpec::CaptionRow& row, const ResultsSpec::Heads& h, const char* set,
                const sim::Dataset& data, CaptionEval* keep = nullptr) {
    const std::string key = detail::concat("captions|", h.model, "|", h.aux, "|", set, "|", row.decoded, "|",
                                           row.well_formed_first ? int(*row.well_formed_first) : -1);
    return once(key, [&] {
      const Loaded& m = load(h, true);
      CaptionEval ev = evaluate_captions(m.model, *m.heads, data, caption_options(spec_, row, *m.heads));
      json j = ev.to_json(0);
      if (keep) *keep = std::move(ev);
      return j;
    });
  }

  // One generation cell: `model_path` ("" for random / demonstrator) at one evaluation seed.
  json generation(GenerationMode mode, const std::string& model_path, uint64_t eval_seed,
                  GenerationSheet* sheet = nullptr) {
    const std::string key = detail::concat("generation|", static_cast<int>(mode), "|", model_path, "|", eval_seed);
    return once(key, [&] {
      GenerationOptions o;
      o.mode = mode;
      o.episodes = spec_.episodes;
      o.horizon = spec_.horizon;
      o.seed = eval_seed;
      o.split = "unseen";
      if (sheet) o.on_episode = sheet->recorder();
      const Loaded* m = model_path.empty() ? nullptr : &load({model_path, ""}, true);
      json j = evaluate_generation(m ? &m->model : nullptr, m ? &*m->heads : nullptr, o).to_json();
      j["seed"] = eval_seed;
      return j;
    });
  }

 private:
  struct Loaded {
    models::ClaspModel model;
    std::optional<heads::Heads> heads;  // loaded when a cell first needs them
  };
  template <typename Fn>
  json once(const std::string& key, Fn&& measure) {
    const auto it = done_.find(key);
    return it != done_.end() ? it->second : done_[key] = measure();
  }
  // The last model file (and heads, "" = bundled) loaded, kept for the next cell.
  const Loaded& load(const ResultsSpec::Heads& h, bool with_heads) {
    if (!loaded_ || loaded_key_.model != h.model || loaded_key_.aux != h.aux) {
      loaded_.reset();
      loaded_.emplace(Loaded{models::ClaspModel::load(spec_.path(h.model)), std::nullopt});
      loaded_key_ = h;
    }
    if (with_heads && !loaded_->heads) loaded_->heads = heads::Heads::load(spec_.path(h.aux.empty() ? h.model : h.aux));
    return *loaded_;
  }

  const ResultsSpec& spec_;
  const sim::Dataset& unseen_;
  std::map<std::string, json> done_;
  std::optional<Loaded> loaded_;
  ResultsSpec::Heads loaded_key_;
};

// A rate of every record, in percent.
std::vector<double> percents(const json& records, const std::string& pointer) {
  std::vector<double> v;
  for (const auto& r : records) v.push_back(100 * r.at(json::json_pointer(pointer)).get<double>());
  return v;
}

std::string percent_cell(const json& records, const std::string& pointer) {
  return seed_cell(percents(records, pointer));
}

// Per training seed: the mean over its evaluation seeds of a rate (percent).
std::vector<double> per_model_rates(const json& models, const std::string& pointer) {
  std::vector<double> v;
  for (const auto& evals : models) v.push_back(mean(percents(evals, pointer)));
  return v;
}

// Table III's rows' records as [training seed][evaluation seed]; random and the demonstrator,
// which train nothing, as one "seed" of every evaluation seed, so that their cell is the mean
// and spread over evaluation seeds.
std::string generation_cell(const json& row, const std::string& pointer) {
  if (row["models"].empty()) return percent_cell(row["baseline"], pointer);
  return seed_cell(per_model_rates(row["models"], pointer));
}

// The chart's panels: Table I's four cells per row, Table II's exact label on unseen, Table
// III's useful rate, each with the paper's figure.
std::vector<ChartPanel> chart_panels(const ResultsSpec& spec, const json& r) {
  ChartPanel t1{"Table I: zero-shot retrieval, strict (%)", {}};
  const char* names[4] = {"text R@1", "text R@5", "behaviour R@1", "behaviour R@5"};
  for (size_t i = 0; i < spec.table1.size(); ++i)
    for (int c = 0; c < 4; ++c) {
      ChartBar b{std::string(names[c]) + ": " + spec.table1[i].chart_label, {},
                 spec.table1[i].paper[static_cast<size_t>(c)]};
      for (const auto& p : r["table1"][i]["per_seed"])
        b.seeds.push_back(p[c < 2 ? "text_to_behaviour" : "behaviour_to_text"]["strict"][c % 2 ? "R@5" : "R@1"].get<double>());
      t1.bars.push_back(b);
    }
  ChartPanel t2{"Table II: captions, exact label (%)", {}};
  for (size_t i = 0; i < spec.table2.size(); ++i)
    t2.bars.push_back({spec.table2[i].name, percents(r["table2"][i]["per_seed"], "/unseen/accuracy"),
                       spec.table2[i].paper});
  ChartPanel t3{"Table III: useful trajectories (%)", {}};
  for (size_t i = 0; i < spec.table3.size(); ++i) {
    const json& rj = r["table3"][i];
    t3.bars.push_back({spec.table3[i].name,
                       rj["models"].empty() ? percents(rj["baseline"], "/useful_rate")
                                            : per_model_rates(rj["models"], "/useful_rate"),
                       spec.table3[i].paper});
  }
  return {t1, t2, t3};
}

}  // namespace

std::string seed_cell(const std::vector<double>& values) {
  if (values.empty()) return "";
  if (values.size() == 1) return fixed1(values[0]);
  std::string cell;
  for (size_t i = 0; i < values.size(); ++i) cell += (i ? " / " : "") + fixed1(values[i]);
  const SeedStats st = seed_stats(values);
  return cell + " (" + fixed1(st.mean) + " ± " + fixed1(st.sd) + ")";
}

namespace {

using Clock = std::chrono::steady_clock;

void check_inputs(const ResultsSpec& spec) {
  if (const auto missing = missing_inputs(spec); !missing.empty()) {
    std::string list;
    for (const auto& f : missing) list += "\n  " + f;
    throw Error(ErrorCode::kNotFound,
                "results: missing inputs (bash experiments/reproduce.sh trains them):" + list);
  }
}

// Table (A)'s tables spec, when the spec names one; without --train-ablations its runs must exist.
std::optional<TablesSpec> ablation_tables(const ResultsSpec& spec, const ResultsOptions& options,
                                          TablesOptions& ablation_options) {
  std::optional<TablesSpec> tables;
  if (!spec.ablations.empty()) {
    tables = TablesSpec::load(spec.path(spec.ablations));
    ablation_options.out_dir = spec.path(spec.ablations_out);
    ablation_options.threads = options.threads;
    ablation_options.progress = false;
    if (!options.train_ablations)
      for (const auto& b : run_bundles(*tables, ablation_options.out_dir))
        CLASP_CHECK_CODE(fs::exists(b), ErrorCode::kNotFound, "results: Table (A)'s ", b,
                         " is missing (--train-ablations trains it in-process)");
  }
  return tables;
}

// The contact sheets' episodes, drawn once every cell is measured, so that a failed run leaves
// the page and its images as they were.
struct Sheets {
  std::optional<CaptionEval> captions;
  GenerationSheet text;
  std::string generation_title;
};

void measure_table1(const ResultsSpec& spec, Cells& cells, json& results, Clock::time_point t_all) {
  for (const auto& row : spec.table1) {
    json per = json::array();
    for (const auto& m : row.models) per.push_back(cells.retrieval(m));
    results["table1"].push_back({{"name", row.name}, {"per_seed", per}});
    spdlog::info("Table I {}: {:.0f} s", row.name, seconds_since(t_all));
  }
}

void measure_table2(const ResultsSpec& spec, Cells& cells, const sim::Dataset& unseen, const sim::Dataset& fresh,
                    Sheets& sheets, json& results, Clock::time_point t_all) {
  for (size_t ri = 0; ri < spec.table2.size(); ++ri) {
    const auto& row = spec.table2[ri];
    json per = json::array();
    for (size_t si = 0; si < row.seeds.size(); ++si) {
      const auto& h = row.seeds[si];
      json rec = {{"model", h.model}, {"aux", h.aux}};
      for (const auto& [set, data] : {std::pair{"unseen", &unseen}, {"fresh", &fresh}}) {
        CaptionEval* keep = nullptr;
        if (ri == 0 && si == 0 && std::string(set) == "unseen") keep = &sheets.captions.emplace();
        rec[set] = cells.captions(row, h, set, *data, keep);
      }
      per.push_back(rec);
    }
    results["table2"].push_back({{"name", row.name}, {"per_seed", per}});
    spdlog::info("Table II {}: {:.0f} s", row.name, seconds_since(t_all));
  }
}

void measure_table3(const ResultsSpec& spec, Cells& cells, Sheets& sheets, json& results, Clock::time_point t_all) {
  bool sheet_pending = !spec.generation_sheet.empty();  // the first text row's first run
  for (const auto& row : spec.table3) {
    json rj = {{"name", row.name}, {"models", json::array()}, {"baseline", json::array()}};
    if (row.models.empty()) {
      for (uint64_t e : spec.eval_seeds) rj["baseline"].push_back(cells.generation(row.mode, "", e));
    }
    for (const auto& m : row.models) {
      json evals = json::array();
      for (uint64_t e : spec.eval_seeds) {
        const bool sheet_here = sheet_pending && row.mode == GenerationMode::kText;
        evals.push_back(cells.generation(row.mode, m, e, sheet_here ? &sheets.text : nullptr));
        if (sheet_here) {
          sheets.generation_title = "text-conditioned generation: " + m + ", unseen layouts, seed " +
                                    std::to_string(e) + ", " + std::to_string(spec.horizon) +
                                    " steps (start | end)";
          sheet_pending = false;
        }
      }
      rj["models"].push_back(evals);
    }
    results["table3"].push_back(rj);
    spdlog::info("Table III {}: {:.0f} s", row.name, seconds_since(t_all));
  }
}

void measure_loss_ablations(const ResultsSpec& spec, Cells& cells, const sim::Dataset& unseen, json& results,
                            Clock::time_point t_all) {
  results["loss_ablations"] = json::array();
  for (const auto& row : spec.loss_ablations) {
    json rj = {{"name", row.name}, {"retrieval", cells.retrieval(row.model)}};
    rj["captions"] = cells.captions({}, row.captions, "unseen", unseen);
    for (auto mode : {GenerationMode::kText, GenerationMode::kPrior}) {
      json evals = json::array();
      for (uint64_t e : spec.eval_seeds) evals.push_back(cells.generation(mode, row.generation, e));
      rj[mode == GenerationMode::kText ? "text" : "prior"] = evals;
    }
    results["loss_ablations"].push_back(rj);
    spdlog::info("ablation {}: {:.0f} s", row.name, seconds_since(t_all));
  }
}

// The chart, the contact sheets, results.json and the page (written whole or not at all: a
// temporary file renamed over it).
void write_outputs(const ResultsSpec& spec, const json& results, const std::string& page, Sheets& sheets,
                   const sim::Dataset& unseen, Clock::time_point t_all) {
  if (!spec.chart.empty())
    write_results_chart(chart_panels(spec, results), "CLASP on the simulated board against the paper",
                        spec.path(spec.chart));
  if (sheets.captions && !spec.caption_sheet.empty())
    caption_sheet(*sheets.captions, unseen, spec.sheet_examples,
                  "captions: " + spec.table2[0].seeds[0].model + " on " + spec.unseen + ", beam " +
                      std::to_string(spec.beam),
                  spec.path(spec.caption_sheet));
  if (!sheets.generation_title.empty()) sheets.text.write(sheets.generation_title, spec.path(spec.generation_sheet));
  fs::create_directories(spec.path(spec.out));
  std::ofstream(spec.path(spec.out + "/results.json")) << results.dump(1) << "\n";
  const std::string doc = spec.path(spec.doc), tmp = doc + ".tmp";
  {
    std::ofstream out(tmp);
    out << page;
    out.flush();
    CLASP_CHECK_CODE(out.good(), ErrorCode::kIo, "cannot write ", tmp);
  }
  fs::rename(tmp, doc);
  spdlog::info("wrote {} in {:.0f} s", doc, seconds_since(t_all));
}

}  // namespace

json run_results(const ResultsSpec& spec, const ResultsOptions& options) {
  const auto t_all = Clock::now();
  check_inputs(spec);
  TablesOptions ablation_options;
  const std::optional<TablesSpec> tables = ablation_tables(spec, options, ablation_options);
  json results = {{"table1", json::array()}, {"table2", json::array()}, {"table3", json::array()}};
  Sheets sheets{std::nullopt, GenerationSheet(spec.generation_sheet.empty() ? 0 : spec.sheet_examples), ""};
  const auto unseen = sim::load_dataset(spec.path(spec.unseen));
  const auto fresh = sim::load_dataset(spec.path(spec.fresh));
  Cells cells(spec, unseen);

  measure_table1(spec, cells, results, t_all);
  measure_table2(spec, cells, unseen, fresh, sheets, results, t_all);
  measure_table3(spec, cells, sheets, results, t_all);
  measure_loss_ablations(spec, cells, unseen, results, t_all);
  if (tables) {
    results["ablations"] = run_tables(*tables, ablation_options);
    spdlog::info("Table (A): {:.0f} s", seconds_since(t_all));
  }

  results["seconds"] = seconds_since(t_all);
  const std::string page = results_markdown(spec, results);
  write_outputs(spec, results, page, sheets, unseen, t_all);
  return results;
}

namespace {

// A spec path as the page links it: relative to the page's directory.
std::string doc_link(const ResultsSpec& spec, const std::string& rel) {
  const fs::path doc_dir = fs::path(spec.path(spec.doc)).parent_path();
  return fs::path(spec.path(rel)).lexically_relative(doc_dir).string();
}

// The title, the date and how the page was made.
void markdown_header(std::ostream& md, const ResultsSpec& spec, const json& r) {
  const std::time_t now = std::time(nullptr);
  char date[16];
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  md << "# Results\n\n"
     << "Written by `clasp-eval all --spec experiments/configs/results.json` on " << date
     << " in " << static_cast<int>(r.value("seconds", 0.0))
     << " s; do not edit by hand. Every model is named in the spec; `bash experiments/reproduce.sh` "
        "trains what is missing first (hours on 2 cores) and then writes this page. How each recipe "
        "was chosen, and every run before it: [notebook.md](notebook.md).\n\n"
     << "Test set: the unseen split (" << spec.unseen
     << ": held-out label combinations and held-out words). Cells are training seeds 1 / 2 / 3 "
        "(mean ± sample sd) where a row has three; one figure where it is one model.\n\n";
}

void markdown_table1(std::ostream& md, const ResultsSpec& spec, const json& r) {
  md << "## Table I: zero-shot retrieval (gallery " << spec.retrieval.gallery << " x "
     << spec.retrieval.galleries << ", " << models::score_name(spec.retrieval.score) << ", strict)\n\n"
     << "A hit: the query's own partner in the top k of its gallery; every gallery member is "
        "queried. The paper's figures come from 15 queries.\n\n"
     << "| model | text R@1 | text R@5 | behaviour R@1 | behaviour R@5 | paper (text R@1 / R@5, "
        "behaviour R@1 / R@5) |\n|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < spec.table1.size(); ++i) {
    const auto& row = spec.table1[i];
    const json& per = r["table1"][i]["per_seed"];
    auto cell = [&](const char* side, const char* k) {
      std::vector<double> v;
      for (const auto& p : per) v.push_back(p[side]["strict"][k].get<double>());
      return seed_cell(v);
    };
    md << "| " << row.name << " | " << cell("text_to_behaviour", "R@1") << " | "
       << cell("text_to_behaviour", "R@5") << " | " << cell("behaviour_to_text", "R@1") << " | "
       << cell("behaviour_to_text", "R@5") << " | " << fixed1(row.paper[0]) << " / "
       << fixed1(row.paper[1]) << ", " << fixed1(row.paper[2]) << " / " << fixed1(row.paper[3]) << " |\n";
  }
  md << "\nBehaviour R@5 misses (queries, over all galleries, by the query's label):";
  for (size_t i = 0; i < spec.table1.size(); ++i) {
    int misses = 0, queries = 0;
    for (const auto& p : r["table1"][i]["per_seed"]) {
      for (const auto& m : p["behaviour_to_text"]["r5_misses"]) misses += m["queries"].get<int>();
      queries += p["gallery"].get<int>() * p["galleries"].get<int>();
    }
    md << (i ? "; " : " ") << spec.table1[i].name << " " << misses << " of " << queries;
  }
  md << ".\n\n";
}

void markdown_table2(std::ostream& md, const ResultsSpec& spec, const json& r) {
  md << "## Table II: caption accuracy (beam " << spec.beam << ")\n\n"
     << "Exact label: the caption parses (instruction grammar) to the episode's label. Describes: "
        "the caption's command, posed at the episode's first state, is achieved at its last (the "
        "paper judged by watching). Fresh: 300 new episodes of the training tasks (the paper's "
        "setting). CLASP rows caption in the daemon's order (the beam re-ranked in the aligned "
        "space); Seq2Seq has no aligned space, so the beam's own best.\n\n"
     << "| model | unseen: exact label | paper | unseen: describes | unseen: well-formed | "
        "held-out combinations: exact | seen labels: exact | fresh: exact | fresh: describes |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < spec.table2.size(); ++i) {
    const json& per = r["table2"][i]["per_seed"];
    auto cell = [&](const std::string& pointer) { return percent_cell(per, pointer); };
    md << "| " << spec.table2[i].name << " | " << cell("/unseen/accuracy") << " | "
       << fixed1(spec.table2[i].paper) << " | " << cell("/unseen/describes") << " | "
       << cell("/unseen/well_formed") << " | " << cell("/unseen/by_subgroup/held_out_label/accuracy")
       << " | " << cell("/unseen/by_subgroup/seen_label/accuracy") << " | " << cell("/fresh/accuracy")
       << " | " << cell("/fresh/describes") << " |\n";
  }
  const json& first = r["table2"][0]["per_seed"][0];
  for (const char* set : {"unseen", "fresh"})
    md << "\n" << set << ": a uniformly random label describes the behaviour "
       << fixed1(100 * first[set]["chance_describes"].get<double>())
       << " % of the time; a captioner whose every caption describes it, naming one of the labels "
          "that do at random, has the exact label "
       << fixed1(100 * first[set]["uniform_describer_exact"].get<double>()) << " %.\n";
}

void markdown_table3(std::ostream& md, const ResultsSpec& spec, const json& r) {
  md << "\n## Table III: useful trajectories, " << spec.horizon << " steps (" << spec.episodes
     << " unseen layouts x evaluation seeds";
  for (size_t i = 0; i < spec.eval_seeds.size(); ++i) md << (i ? ", " : " ") << spec.eval_seeds[i];
  md << ")\n\nUseful: a block moved at least 3 cm and none left the board. Learned rows: training "
        "seeds 1 / 2 / 3, each the mean over the evaluation seeds; random and the demonstrator: "
        "the mean ± sd over the evaluation seeds.\n\n"
     << "| mode | useful | paper | commanded task achieved at the end | pushed off | nothing moved |\n"
     << "|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < spec.table3.size(); ++i) {
    const auto& row = spec.table3[i];
    const json& rj = r["table3"][i];
    const bool commanded = row.mode != GenerationMode::kPrior;  // a prior draw has no command
    md << "| " << row.name << " | " << generation_cell(rj, "/useful_rate") << " | "
       << (row.paper ? fixed1(*row.paper) : "") << " | "
       << (commanded ? generation_cell(rj, "/final_success_rate") : "") << " | "
       << generation_cell(rj, "/pushed_off_rate") << " | " << generation_cell(rj, "/still_rate") << " |\n";
  }
}

// Table III's commanded rows (text and the demonstrator), by task family.
void markdown_table3_families(std::ostream& md, const ResultsSpec& spec, const json& r) {
  md << "\n### Table III, beyond the paper: the commanded task achieved at the end, by family\n\n| family";
  std::vector<size_t> commanded_rows;
  for (size_t i = 0; i < spec.table3.size(); ++i)
    if (spec.table3[i].mode == GenerationMode::kText || spec.table3[i].mode == GenerationMode::kDemonstrator) {
      commanded_rows.push_back(i);
      md << " | " << spec.table3[i].name;
    }
  md << " |\n|---";
  for (size_t k = 0; k < commanded_rows.size(); ++k) md << "|---";
  md << "|\n";
  for (int f = 0; f < sim::kNumTaskFamilies; ++f) {
    const std::string fam(sim::family_name(static_cast<sim::TaskFamily>(f)));
    md << "| " << fam;
    for (size_t i : commanded_rows)
      md << " | " << generation_cell(r["table3"][i], "/by_family/" + fam + "/final_success_rate");
    md << " |\n";
  }
}

void markdown_loss_ablations(std::ostream& md, const ResultsSpec& spec, const json& r) {
  if (!spec.loss_ablations.empty()) {
    md << "\n## Ablations of the total loss at the joint row's budget (training seed 1)\n\n"
       << "b1 L_align + b2 L_caption + b3 L_pi with one auxiliary term off, trained as the joint row "
          "(the same configs, data, epochs and seed). A head whose term is off is trained afterwards "
          "on the frozen encoder with the shipped heads' recipe. Measured as Tables I-III: gallery "
       << spec.retrieval.gallery << " x " << spec.retrieval.galleries << " strict; beam " << spec.beam
       << " on unseen; " << spec.horizon << " steps, the mean over evaluation seeds.\n\n"
       << "| run | betas (align, caption, policy) | text R@1 | text R@5 | behaviour R@1 | behaviour R@5 "
          "| caption exact | text-conditioned useful | prior useful |\n|---|---|---|---|---|---|---|---|---|\n";
    for (size_t i = 0; i < spec.loss_ablations.size(); ++i) {
      const auto& row = spec.loss_ablations[i];
      const json& rj = r["loss_ablations"][i];
      const json& ret = rj["retrieval"];
      auto rate = [&](const char* mode) { return seed_cell({mean(percents(rj[mode], "/useful_rate"))}); };
      md << "| " << row.name << " | " << fixed1(row.betas[0]) << ", " << fixed1(row.betas[1]) << ", "
         << fixed1(row.betas[2]) << " | " << fixed1(ret["text_to_behaviour"]["strict"]["R@1"].get<double>())
         << " | " << fixed1(ret["text_to_behaviour"]["strict"]["R@5"].get<double>()) << " | "
         << fixed1(ret["behaviour_to_text"]["strict"]["R@1"].get<double>()) << " | "
         << fixed1(ret["behaviour_to_text"]["strict"]["R@5"].get<double>()) << " | "
         << fixed1(100 * rj["captions"]["accuracy"].get<double>()) << " | " << rate("text") << " | "
         << rate("prior") << " |\n";
    }
  }
}

// The chart and the contact sheets.
void markdown_figures(std::ostream& md, const ResultsSpec& spec) {
  if (!spec.chart.empty())
    md << "\n## Every headline cell against the paper\n\n![the headline cells against the paper]("
       << doc_link(spec, spec.chart) << ")\n";
  md << "\n## Contact sheets\n\n";
  if (!spec.caption_sheet.empty())
    md << "Captions of unseen behaviours (" << spec.table2[0].name << ", training seed 1; start "
       << "with the true instruction | end with the caption):\n\n![captions of unseen behaviours]("
       << doc_link(spec, spec.caption_sheet) << ")\n\n";
  if (!spec.generation_sheet.empty())
    md << "Text-conditioned behaviours (start | end, with the command and the outcome):\n\n"
       << "![text-conditioned generation](" << doc_link(spec, spec.generation_sheet) << ")\n\n";
}

// Table (A), its headings marked as (A)'s.
void markdown_table_a(std::ostream& md, const ResultsSpec& spec, const json& r) {
  if (r.contains("ablations")) {
    std::string a = tables_markdown(r["ablations"]);
    for (size_t at = a.find("### Table"); at != std::string::npos; at = a.find("### Table", at + 4))
      a.replace(at, 9, "### (A) Table");
    md << "## (A) Ablations of the total loss b1 L_align + b2 L_caption + b3 L_pi\n\n"
       << "Joint runs at a small budget (" << spec.ablations
       << "; each run from scratch, a head whose term is off trained afterwards on the frozen "
          "encoder), so the terms' effects compare at equal steps.\n\n"
       << a;
  }
}

}  // namespace

std::string results_markdown(const ResultsSpec& spec, const json& r) {
  std::ostringstream md;
  markdown_header(md, spec, r);
  markdown_table1(md, spec, r);
  markdown_table2(md, spec, r);
  markdown_table3(md, spec, r);
  markdown_table3_families(md, spec, r);
  markdown_loss_ablations(md, spec, r);
  markdown_figures(md, spec);
  markdown_table_a(md, spec, r);
  return md.str();
}

}  // namespace clasp::experiments
