// A one-line terminal progress bar for long tools (dataset generation, training): done/total,
// rate, ETA and a caller-supplied status (e.g. loss terms). Redraws at most 10 times a second;
// on a non-terminal it prints a plain line every ~10% instead, so logs stay readable.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace clasp {

class ProgressBar {
 public:
  ProgressBar(std::string label, uint64_t total, std::FILE* out = stderr);
  /// Sets the absolute progress and an optional status string.
  void update(uint64_t done, const std::string& status = "");
  /// Draws the final state and ends the line.
  void finish(const std::string& status = "");
  double elapsed_seconds() const;

 private:
  void draw(bool final);

  std::string label_;
  uint64_t total_;
  uint64_t done_ = 0;
  std::string status_;
  std::FILE* out_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  uint64_t last_plain_decile_ = 0;
};

}  // namespace clasp
