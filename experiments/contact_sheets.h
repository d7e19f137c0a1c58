// Contact sheets of measured behaviours, rendered offscreen: captioned unseen behaviours (start
// with the truth | end with the caption) and generated ones (start with the command | end with
// the outcome). Used by the results page, Table (A) and `clasp-eval caption|generate --sheet`.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "experiments/caption_eval.h"
#include "sim/episode_io.h"
#include "sim/state.h"

namespace clasp::experiments {
/// A contact sheet of captioned behaviours: the start frame (with the true instruction) and the
/// end frame (with the caption, right or wrong) of the first `n` episodes of `data`, whose
/// captions `ev` holds in dataset order. n <= 0 or no episodes: nothing written.
void caption_sheet(const CaptionEval& ev, const sim::Dataset& data, int n, const std::string& title,
                   const std::string& path);

/// A contact sheet of generated behaviours: the start and end frame of the first `n` episodes,
/// with the command and the outcome. Pass recorder() as GenerationOptions::on_episode, then write().
class GenerationSheet {
 public:
  explicit GenerationSheet(int n) : n_(n) {}
  std::function<void(int, const std::string&, const std::vector<sim::BoardState>&, bool, bool)>
  recorder();
  /// Renders the recorded episodes into one PNG (nothing recorded: nothing written).
  void write(const std::string& title, const std::string& path) const;

 private:
  struct Shot {
    std::string command;
    sim::BoardState start, end;
    bool useful = false, success = false;
  };
  int n_;
  std::vector<Shot> shots_;
};

}  // namespace clasp::experiments
