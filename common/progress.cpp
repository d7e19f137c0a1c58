#include "common/progress.h"

#include <unistd.h>

#include <algorithm>

namespace clasp {

ProgressBar::ProgressBar(std::string label, uint64_t total, std::FILE* out)
    : label_(std::move(label)),
      total_(std::max<uint64_t>(total, 1)),
      out_(out),
      tty_(::isatty(::fileno(out)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

double ProgressBar::elapsed_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressBar::update(uint64_t done, const std::string& status) {
  done_ = std::min(done, total_);
  status_ = status;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    draw(false);
  } else {
    const uint64_t decile = done_ * 10 / total_;
    if (decile > last_plain_decile_) {
      last_plain_decile_ = decile;
      draw(false);
    }
  }
}

void ProgressBar::finish(const std::string& status) {
  done_ = total_;
  if (!status.empty()) status_ = status;
  draw(true);
}

void ProgressBar::draw(bool final) {
  const double t = elapsed_seconds();
  const double rate = t > 0 ? static_cast<double>(done_) / t : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0.0;
  const int width = 28;
  const int filled = static_cast<int>(width * done_ / total_);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(width, '.');
  std::fprintf(out_, "%s%s [%s] %llu/%llu %.1f/s %s %.0fs %s%s", tty_ ? "\r\033[K" : "",
               label_.c_str(), bar.c_str(), static_cast<unsigned long long>(done_),
               static_cast<unsigned long long>(total_), rate, final ? "took" : "eta",
               final ? t : eta, status_.c_str(), (final || !tty_) ? "\n" : "");
  std::fflush(out_);
}

}  // namespace clasp
