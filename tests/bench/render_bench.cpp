// Rendered frames/s at 320x180 (and 640x360), frame-encoder time per frame on separated layouts
// and on layouts where same-coloured blocks touch (the split path), and render + encode per step.
// Layouts are seeded; items/s is frames/s.
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "sim/render/encoder_eval.h"
#include "sim/render/frame_encoder.h"
#include "sim/render/renderer.h"

namespace {

using namespace clasp::sim;
using namespace clasp::sim::render;

constexpr int kLayouts = 64;

const std::vector<BoardState>& layouts(double touching) {
  static const std::vector<BoardState> sep = held_out_layouts(42, kLayouts, {0.0, 0.0});
  static const std::vector<BoardState> touch = held_out_layouts(43, kLayouts, {0.3, 0.05});
  static const std::vector<BoardState> all = held_out_layouts(44, kLayouts, {1.0, 0.0});
  return touching == 0.0 ? sep : touching < 1.0 ? touch : all;
}

void BM_Render(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0)), h = w * 9 / 16;
  Renderer r({w, h});
  cv::Mat frame;
  const auto& ls = layouts(0.0);
  size_t k = 0;
  for (auto _ : st) {
    r.render(ls[k++ % ls.size()], frame);
    benchmark::DoNotOptimize(frame.data);
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Render)->Arg(320)->Arg(640)->Unit(benchmark::kMicrosecond);

// Arg: 0 = blocks apart, 1 = 30 % of colours touching + 5 % off board, 2 = every colour touching.
void BM_Encode(benchmark::State& st) {
  const double touching = st.range(0) == 0 ? 0.0 : st.range(0) == 1 ? 0.3 : 1.0;
  Renderer r;
  FrameEncoder enc;
  std::vector<cv::Mat> frames(kLayouts);
  for (int i = 0; i < kLayouts; ++i) r.render(layouts(touching)[i], frames[i]);
  std::array<float, kStateDim> out{};
  size_t k = 0;
  for (auto _ : st) {
    enc.encode(frames[k++ % frames.size()], out);
    benchmark::DoNotOptimize(out.data());
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Encode)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_RenderEncode(benchmark::State& st) {
  Renderer r;
  FrameEncoder enc;
  cv::Mat frame;
  std::array<float, kStateDim> out{};
  const auto& ls = layouts(0.3);
  size_t k = 0;
  for (auto _ : st) {
    r.render(ls[k++ % ls.size()], frame);
    enc.encode(frame, out);
    benchmark::DoNotOptimize(out.data());
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_RenderEncode)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
