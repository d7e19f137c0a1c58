// The results page's figure: every headline cell as a horizontal bar against the paper's figure,
// so that a person sees at a glance where the project stands (experiments/results_page.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace clasp::experiments {

struct ChartBar {
  std::string label;
  std::vector<double> seeds;    // percentages, one per training (or evaluation) seed
  std::optional<double> paper;  // the paper's figure, percent
};
struct ChartPanel {
  std::string title;
  std::vector<ChartBar> bars;
};

/// A percentage with one decimal, or two where one would round it onto a bound it does not reach:
/// 99.97 is "99.97", not "100.0" (an R@5 that misses 1 query in 3,000 must not read as 100).
std::string percent_text(double v);

/// One PNG: a panel per table, a bar per cell on a 0-100 % axis (the seeds' mean, each seed a
/// dot, +- one sample sd), the paper's figure as a red tick, the figures written beside it.
/// Values outside [0, 100] or not finite -> clasp::Error.
void write_results_chart(const std::vector<ChartPanel>& panels, const std::string& title,
                         const std::string& path);

}  // namespace clasp::experiments
