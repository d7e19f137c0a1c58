#include "models/train/trainer.h"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <malloc.h>
#include <memory>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <omp.h>

#include "common/progress.h"
#include "models/optim/adamw.h"
#include "models/train/batch_order.h"
#include "models/train/text_negatives.h"
#include "models/train/word_dropout.h"

namespace clasp::models {

namespace {
// unk_dropout > 0 (training) replaces words by <unk> with draws from `rng`.
ClaspBatch<float> make_batch(const std::vector<PreparedEpisode>& data,
                             std::span<const size_t> idx, std::span<const size_t> phrasing,
                             double unk_dropout = 0, Rng* rng = nullptr) {
  ClaspBatch<float> b;
  std::vector<const MatF*> steps;
  for (size_t k = 0; k < idx.size(); ++k) {
    const auto& e = data[idx[k]];
    b.tokens.push_back(e.phrasings[phrasing[k] % e.phrasings.size()]);
    if (unk_dropout > 0) drop_words_to_unk(b.tokens.back(), unk_dropout, *rng);
    steps.push_back(&e.steps);
  }
  ClaspModel::pack_steps(steps, b.steps, b.layout);
  return b;
}

void set_threads(int n) {
  Eigen::setNbThreads(n);
  omp_set_num_threads(n);
}

// Every step allocates activations of a few MB. glibc serves blocks above 128 KiB with fresh
// mmaps and returns them on free, so each step page-faults its whole working set again; in this
// VM first touch runs at ~0.5 GB/s (the machine's measured anchors, in the project's notes) and
// dominated the step time (perf: ~45% in exc_page_fault, docs/models.md). Keeping freed memory
// in the heap fixes that.
void keep_heap_memory() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

AdamW make_optimiser(const TrainConfig& tc, const nlohmann::json& state) {
  AdamWConfig ac;
  ac.lr = tc.lr;
  ac.weight_decay = tc.weight_decay;
  ac.clip_norm = tc.clip_norm;
  AdamW opt(ac);
  opt.set_steps(state.value("step", int64_t{0}));
  return opt;
}

// Near-miss text negatives when the config asks for them (episodes must list near misses).
std::unique_ptr<TextNegatives> make_negatives(ClaspModel& model,
                                              const std::vector<PreparedEpisode>& train) {
  const TrainConfig& tc = model.config().train;
  if (tc.text_negatives <= 0) return nullptr;
  auto negatives = std::make_unique<TextNegatives>(model);
  const bool listed = std::any_of(train.begin(), train.end(),
                                  [](const PreparedEpisode& e) { return !e.near_misses.empty(); });
  CLASP_CHECK(listed, "train.text_negatives ", tc.text_negatives,
              ": no episode lists near misses (prepare_episodes with this model's config)");
  return negatives;
}

// The per-epoch history a resumed model carries in its train state.
std::vector<EpochStats> saved_history(const nlohmann::json& state) {
  std::vector<EpochStats> history;
  if (state.contains("history"))
    for (const auto& h : state["history"]) {
      EpochStats s;
      s.epoch = h.value("epoch", 0);
      s.loss = h.value("loss", 0.0);
      s.val_loss = h.value("val_loss", -1.0);
      s.temperature = h.value("temperature", 0.0);
      history.push_back(s);
    }
  return history;
}

// What every epoch of one training run shares: the data, the optimiser and its schedule, the
// parameters, the negatives' sampler and the progress bar.
struct RunState {
  ClaspModel& model;
  const std::vector<PreparedEpisode>& train;
  const TrainConfig& tc;
  AdamW opt;
  size_t bs;
  int64_t steps_per_epoch;
  LrSchedule sched;
  ParamList<float> params;
  std::unique_ptr<TextNegatives> negatives;
  std::unique_ptr<ProgressBar> bar;
  int64_t done = 0;  // steps of this run
  std::chrono::steady_clock::time_point clock0;

  RunState(ClaspModel& m, const std::vector<PreparedEpisode>& data, const nlohmann::json& state)
      : model(m), train(data), tc(m.config().train), opt(make_optimiser(tc, state)),
        bs(std::min(static_cast<size_t>(tc.batch_size), data.size())),
        steps_per_epoch(static_cast<int64_t>(data.size() / bs)),
        sched{tc.lr, tc.warmup_steps, steps_per_epoch * tc.epochs, parse_decay(tc.decay),
              tc.min_lr_ratio} {
    model.net().collect(params);
    negatives = make_negatives(model, train);
    clock0 = std::chrono::steady_clock::now();
  }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  }
};

// The batch of episodes `idx`, each with its phrasing of the epoch, words dropped to <unk> and,
// from train.text_negatives_after on, its near-miss negatives.
ClaspBatch<float> training_batch(RunState& r, std::span<const size_t> idx,
                                 const std::vector<size_t>& phrasing, int epoch, Rng& rng,
                                 Rng& negative_rng) {
  std::vector<size_t> ph;
  for (size_t i : idx) ph.push_back(phrasing[i]);
  ClaspBatch<float> batch = make_batch(r.train, idx, ph, r.model.config().text_unk_dropout, &rng);
  if (r.negatives && epoch >= r.tc.text_negatives_after)
    for (size_t i : idx)
      r.negatives->draw(r.train[i].near_misses, r.tc.text_negatives, negative_rng, batch.negative_tokens);
  return batch;
}

// One optimiser step on `batch`; its figures are summed into `es`.
ClaspLosses train_step(RunState& r, const ClaspBatch<float>& batch, Rng& rng, EpochStats& es) {
  es.fill += static_cast<double>(std::accumulate(batch.layout.lengths.begin(),
                                                 batch.layout.lengths.end(), 0)) /
             std::max(batch.layout.rows(), 1);
  zero_grads(r.params);
  const ClaspLosses l = r.model.net().compute(batch, rng.next_u64(), true, true);
  const double lr = r.sched.at(r.opt.steps());
  es.grad_norm += r.opt.step(r.params, lr);
  r.model.net().clamp_scale();
  es.loss += l.total;
  es.clip += l.clip;
  es.kl += l.kl_text + l.kl_behaviour;
  es.temperature = l.temperature;
  es.sigma_text += l.sigma_text;
  es.sigma_behaviour += l.sigma_behaviour;
  es.lr = lr;
  return l;
}

void show_progress(ProgressBar& bar, int64_t done, int epoch, int64_t s, const EpochStats& es,
                   const ClaspLosses& l) {
  char status[160];
  std::snprintf(status, sizeof status, "epoch %d loss %.4f clip %.4f kl %.3f tau %.4f", epoch + 1,
                es.loss / (s + 1), es.clip / (s + 1), es.kl / (s + 1), l.temperature);
  bar.update(static_cast<uint64_t>(done), status);
}

// One epoch: the order, phrasings, noise and dropout all come from Rng::stream(seed, epoch).
EpochStats train_epoch(RunState& r, int epoch) {
  const TrainConfig& tc = r.tc;
  Rng rng = Rng::stream(tc.seed, static_cast<uint64_t>(epoch));
  Rng negative_rng = TextNegatives::epoch_stream(tc.seed, epoch);
  const std::vector<size_t> order =
      epoch_order(r.train, {r.bs, tc.length_buckets, tc.hard_negative_group}, rng);
  std::vector<size_t> phrasing(r.train.size());
  for (auto& p : phrasing) p = rng.below(1u << 30);
  EpochStats es;
  es.epoch = epoch + 1;
  const double t0 = r.elapsed();
  for (int64_t s = 0; s < r.steps_per_epoch; ++s) {
    std::span<const size_t> idx(order.data() + s * r.bs, r.bs);
    const ClaspBatch<float> batch = training_batch(r, idx, phrasing, epoch, rng, negative_rng);
    const ClaspLosses l = train_step(r, batch, rng, es);
    ++r.done;
    if (r.bar) show_progress(*r.bar, r.done, epoch, s, es, l);
  }
  const double n = static_cast<double>(std::max<int64_t>(r.steps_per_epoch, 1));
  es.loss /= n;
  es.clip /= n;
  es.kl /= n;
  es.grad_norm /= n;
  es.fill /= n;
  es.sigma_text /= n;
  es.sigma_behaviour /= n;
  es.step = r.opt.steps();
  es.seconds = r.elapsed() - t0;
  return es;
}

// The epoch's line of the JSON log.
nlohmann::json epoch_record(const EpochStats& es) {
  return {{"epoch", es.epoch},         {"step", es.step},
          {"loss", es.loss},           {"clip", es.clip},
          {"kl", es.kl},               {"temperature", es.temperature},
          {"grad_norm", es.grad_norm}, {"lr", es.lr},
          {"val_loss", es.val_loss},   {"seconds", es.seconds},
          {"fill", es.fill},
          {"sigma_text", es.sigma_text},
          {"sigma_behaviour", es.sigma_behaviour}};
}

// The model with its train state: where to resume and the history so far.
void save_checkpoint(const ClaspModel& model, const std::string& path, const EpochStats& es,
                     const std::vector<EpochStats>& history) {
  nlohmann::json st = {{"epoch", es.epoch}, {"step", es.step}, {"seed", model.config().train.seed},
                       {"history", nlohmann::json::array()}};
  for (const auto& h : history)
    st["history"].push_back({{"epoch", h.epoch}, {"loss", h.loss}, {"val_loss", h.val_loss},
                             {"temperature", h.temperature}});
  model.save(path, &st);
}
}  // namespace

double evaluate_loss(ClaspModel& model, const std::vector<PreparedEpisode>& data, int batch_size,
                     uint64_t seed) {
  double sum = 0;
  int batches = 0;
  for (size_t s = 0; s + 2 <= data.size(); s += batch_size) {
    const size_t n = std::min(data.size() - s, static_cast<size_t>(batch_size));
    if (n < 2) break;
    std::vector<size_t> idx(n), ph(n, 0);
    std::iota(idx.begin(), idx.end(), s);
    sum += model.net().compute(make_batch(data, idx, ph), seed + s, false, false).total;
    ++batches;
  }
  return batches ? sum / batches : 0.0;
}

std::vector<EpochStats> train_clasp(ClaspModel& model, const std::vector<PreparedEpisode>& train,
                                    const std::vector<PreparedEpisode>* val, const TrainRun& run) {
  const TrainConfig& tc = model.config().train;
  CLASP_CHECK(train.size() >= 2, "training needs at least 2 episodes, got ", train.size());
  set_threads(tc.threads);
  keep_heap_memory();
  const nlohmann::json& state = model.train_state();
  const int start_epoch = state.value("epoch", 0);
  RunState r(model, train, state);
  std::vector<EpochStats> history = saved_history(state);
  std::vector<EpochStats> out;
  std::ofstream log;
  if (!run.log_path.empty()) log.open(run.log_path, start_epoch > 0 ? std::ios::app : std::ios::trunc);
  const int64_t total_steps = r.steps_per_epoch * (tc.epochs - start_epoch);
  if (run.progress)
    r.bar = std::make_unique<ProgressBar>("train",
                                          static_cast<uint64_t>(std::max<int64_t>(total_steps, 1)));
  for (int epoch = start_epoch; epoch < tc.epochs; ++epoch) {
    if (run.stop_after_epochs > 0 && epoch - start_epoch >= run.stop_after_epochs) break;
    EpochStats es = train_epoch(r, epoch);
    if (val && val->size() >= 2) es.val_loss = evaluate_loss(model, *val, static_cast<int>(r.bs), 7);
    history.push_back(es);
    out.push_back(es);
    if (log.is_open()) log << epoch_record(es).dump() << "\n" << std::flush;
    const bool last = es.epoch == tc.epochs ||
                      (run.stop_after_epochs > 0 && epoch + 1 - start_epoch == run.stop_after_epochs);
    if (!run.out_path.empty() && (es.epoch % tc.checkpoint_every == 0 || last))
      save_checkpoint(model, run.out_path, es, history);
  }
  if (r.bar) r.bar->finish();
  if (!run.curve_path.empty() && !history.empty()) write_curves_png(history, run.curve_path);
  return out;
}

}  // namespace clasp::models
