// clasp-render-demo: renders a seeded random layout to a PNG (the README's board picture), and
// measures the frame encoder against the true state on held-out random layouts.
//   clasp-render-demo picture --seed 3 --scale 2 --out docs/images/board.png
//   clasp-render-demo eval --frames 500 --seed 1000 [--touching 0.3] [--json out.json]
//   clasp-render-demo eval-sim --episodes 40 --seed 9   (every state of simulated demonstrations)
#include <cstdio>
#include <fstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "common/error.h"
#include "sim/render/encoder_eval.h"
#include "sim/render/layout.h"
#include "sim/render/media.h"
#include "sim/generate.h"
#include "sim/render/renderer.h"

using namespace clasp::sim::render;

int main(int argc, char** argv) {
  CLI::App app{"Render a random Language-Table layout; evaluate the frame encoder"};
  app.require_subcommand(1);
  uint64_t seed = 3;
  int scale = 2, frames = 500, width = 320, height = 180;
  double touching = 0.3, off_board = 0.05;
  std::string out = "board.png", json_path;
  auto* pic = app.add_subcommand("picture", "render one random layout to an image");
  pic->add_option("--seed", seed, "layout seed");
  pic->add_option("--scale", scale, "integer upscale (nearest)")->check(CLI::Range(1, 8));
  pic->add_option("--out", out, "output image (.png)");
  auto* ev = app.add_subcommand("eval", "frame-encoder accuracy on held-out random layouts");
  ev->add_option("--frames", frames, "number of layouts")->check(CLI::Range(1, 1000000));
  ev->add_option("--seed", seed, "first layout seed");
  ev->add_option("--touching", touching, "P(a colour's blocks touch)")->check(CLI::Range(0.0, 1.0));
  ev->add_option("--off-board", off_board, "P(a block is off the board)")->check(CLI::Range(0.0, 1.0));
  ev->add_option("--json", json_path, "also write the figures as JSON here");
  std::string through_clip;
  ev->add_option("--through-clip", through_clip,
                 "encode frames decoded from an MP4 written here (mp4v) instead of the raw renders");
  int episodes = 40;
  auto* es = app.add_subcommand("eval-sim", "frame-encoder accuracy on simulated demonstrations (train split)");
  es->add_option("--episodes", episodes, "number of episodes")->check(CLI::Range(1, 100000));
  es->add_option("--seed", seed, "generation seed");
  es->add_option("--json", json_path, "also write the figures as JSON here");
  for (auto* sub : {pic, ev, es}) {
    sub->add_option("--width", width, "image width")->check(CLI::Range(64, 4096));
    sub->add_option("--height", height, "image height")->check(CLI::Range(36, 4096));
  }
  CLI11_PARSE(app, argc, argv);
  try {
    const RenderConfig config{width, height};
    if (pic->parsed()) {
      Renderer renderer(config);
      clasp::Rng rng(seed);
      cv::Mat frame, big;
      renderer.render(random_layout(rng), frame);
      cv::resize(frame, big, {}, scale, scale, cv::INTER_NEAREST);
      write_image(big, out);
      spdlog::info("wrote {} ({}x{})", out, big.cols, big.rows);
      return 0;
    }
    std::vector<clasp::sim::BoardState> states;
    if (es->parsed()) {
      // Every state of seeded demonstrations: pushes, contacts, blocks leaving the board.
      clasp::sim::GenerateConfig gen;
      gen.seed = seed;
      gen.episodes = static_cast<uint64_t>(episodes);
      clasp::sim::World world(gen.world);
      auto truth = clasp::sim::make_true_state_features();
      for (int i = 0; i < episodes; ++i) {
        const auto ep = clasp::sim::generate_episode(gen, static_cast<uint64_t>(i), world, *truth);
        states.insert(states.end(), ep.states.begin(), ep.states.end());
      }
      spdlog::info("{} episodes, {} states", episodes, states.size());
    } else {
      states = held_out_layouts(seed, frames, {touching, off_board});
    }
    EncoderAccuracy acc;
    if (!through_clip.empty()) {
      Renderer renderer(config);
      std::vector<cv::Mat> rendered(states.size());
      for (size_t i = 0; i < states.size(); ++i) renderer.render(states[i], rendered[i]);
      write_clip(rendered, through_clip, 10.0);
      const auto decoded = read_clip(through_clip);
      CLASP_CHECK(decoded.size() == states.size(), "clip holds ", decoded.size(), " frames, wrote ",
                  states.size());
      acc = score_encoder(config, states, [&](size_t i, cv::Mat& f) { f = decoded[i]; });
    } else {
      acc = evaluate_encoder(config, states);
    }
    const nlohmann::json j = to_json(acc);
    std::printf("%s\n", j.dump(2).c_str());
    if (!json_path.empty()) std::ofstream(json_path) << j.dump(2) << "\n";
    return 0;
  } catch (const clasp::Error& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
