// The commands behind `clasp-sim` (sim/tools/clasp_sim.cpp is only flag parsing): generate a
// split, render one episode to a clip + contact sheet, print dataset statistics.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "sim/generate.h"

namespace clasp::sim {

struct GenerateCommand {
  std::string split = "train";
  uint64_t episodes = 100;
  uint64_t seed = 0;
  std::string out;
  bool frames = false;  // render frames, encode features from pixels, store PNGs
  int threads = 2;
  int max_steps = 200;
  std::string effector = "kinematic";  // or "motor" (see docs/simulator.md for the comparison)
  int substeps = 10;                   // physics substeps per 0.1 s control step
};
/// Generates and saves a dataset, drawing a progress bar and printing success per family to `log`.
void run_generate(const GenerateCommand& cmd, std::ostream& log);

struct RenderCommand {
  std::string data;
  uint64_t episode = 0;  // index within the dataset
  std::string out_prefix;
  int sheet_frames = 12;  // frames on the contact sheet, evenly spaced
};
/// Writes PREFIX.mp4 and PREFIX.png (contact sheet titled with the instruction).
void run_render(const RenderCommand& cmd, std::ostream& log);

/// Prints counts, steps, success per family, labels and phrasings of the dataset in `dir`, and
/// physical sanity figures (largest block displacement in one step, blocks off the board at the end).
void run_stats(const std::string& dir, std::ostream& log);

}  // namespace clasp::sim
