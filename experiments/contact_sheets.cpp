#include "experiments/contact_sheets.h"

#include <opencv2/core.hpp>

#include "sim/render/media.h"
#include "sim/render/renderer.h"

namespace clasp::experiments {

std::function<void(int, const std::string&, const std::vector<sim::BoardState>&, bool, bool)>
GenerationSheet::recorder() {
  return [this](int i, const std::string& command, const std::vector<sim::BoardState>& states,
                bool useful, bool success) {
    if (i < n_ && !states.empty())
      shots_.push_back({command, states.front(), states.back(), useful, success});
  };
}

void GenerationSheet::write(const std::string& title, const std::string& path) const {
  if (shots_.empty()) return;
  sim::render::Renderer r;
  std::vector<cv::Mat> frames;
  for (const auto& s : shots_) {
    cv::Mat a, b;
    r.render(s.start, a);
    r.render(s.end, b);
    sim::render::draw_caption(a, "command: " + s.command);
    sim::render::draw_caption(b, std::string(s.success ? "[done] " : "[not done] ") +
                                     (s.useful ? "useful" : "not useful"));
    frames.push_back(a.clone());
    frames.push_back(b.clone());
  }
  sim::render::write_image(sim::render::contact_sheet(frames, 4, title), path);
}

void caption_sheet(const CaptionEval& ev, const sim::Dataset& unseen, int n, const std::string& title,
                   const std::string& path) {
  sim::render::Renderer r;
  std::vector<cv::Mat> frames;
  for (int i = 0; i < n && i < static_cast<int>(unseen.episodes.size()); ++i) {
    const auto& e = unseen.episodes[static_cast<size_t>(i)];
    const auto& ex = ev.examples[static_cast<size_t>(i)];
    cv::Mat a, b;
    r.render(e.states.front(), a);
    r.render(e.states.back(), b);
    sim::render::draw_caption(a, "truth: " + e.instruction);
    const char* verdict = ex.correct ? "[right] " : ex.describes ? "[describes it] " : "[wrong] ";
    sim::render::draw_caption(b, std::string(verdict) + ex.caption);
    frames.push_back(a.clone());
    frames.push_back(b.clone());
  }
  if (!frames.empty()) sim::render::write_image(sim::render::contact_sheet(frames, 4, title), path);
}

}  // namespace clasp::experiments
