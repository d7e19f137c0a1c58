// Contrastive training of a ClaspModel on a dataset of episodes.
// Each epoch shuffles the episodes and gives every episode ONE phrasing drawn at random from all
// of its phrasings (exposing the one-to-many text <-> behaviour relation), cuts batches of
// batch_size, and takes one AdamW step per batch on the CLASP objective.
// Determinism: epoch e draws everything (order, phrasings, noise, dropout) from
// Rng::stream(seed, e), Eigen/OpenMP run with a fixed thread count, and a resumed run restarts
// at an epoch boundary with the saved AdamW moments, so a resumed run equals an uninterrupted one.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "models/clasp_model.h"
#include "models/train/episode_data.h"

namespace clasp::models {

struct EpochStats {
  int epoch = 0;        // 1-based, completed
  int64_t step = 0;     // optimiser steps so far
  double loss = 0, clip = 0, kl = 0, temperature = 0, grad_norm = 0, lr = 0;
  double val_loss = -1;  // on the validation set (deterministic forward), -1 if none
  double seconds = 0;
  double fill = 0;  // mean share of a batch's padded behaviour rows that are real steps
  double sigma_text = 0, sigma_behaviour = 0;  // mean sigma per tower over the epoch's batches
};

struct TrainRun {
  std::string out_path;       // model file written every checkpoint_every epochs and at the end
  std::string log_path;       // JSON lines, one per epoch ("" = none)
  std::string curve_path;     // PNG of the curves ("" = none)
  bool progress = true;       // progress bar on stderr
  int stop_after_epochs = 0;  // > 0: stop early (tests of resume), still checkpointing
};

/// Trains `model` from its current state (a resumed model continues at train_state.epoch).
/// Returns per-epoch statistics of this run.
std::vector<EpochStats> train_clasp(ClaspModel& model, const std::vector<PreparedEpisode>& train,
                                    const std::vector<PreparedEpisode>* val, const TrainRun& run);

/// Mean CLASP loss over `data` in batches (no dropout, mean embeddings' noise fixed by seed).
double evaluate_loss(ClaspModel& model, const std::vector<PreparedEpisode>& data, int batch_size,
                     uint64_t seed);

/// Draws the training curves (loss, val loss, temperature per epoch) to a PNG with OpenCV.
void write_curves_png(const std::vector<EpochStats>& stats, const std::string& path);

}  // namespace clasp::models
