// clasp-sim: generate a dataset split, render an episode, print dataset statistics.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <iostream>

#include "common/error.h"
#include "sim/dataset_tool.h"

int main(int argc, char** argv) {
  CLI::App app{"clasp-sim: Language-Table board simulator, demonstrator and dataset tool"};
  app.require_subcommand(1);

  clasp::sim::GenerateCommand gen;
  auto* g = app.add_subcommand("generate", "generate a dataset split with the scripted demonstrator");
  g->add_option("--split", gen.split, "train or unseen")->check(CLI::IsMember({"train", "unseen"}));
  g->add_option("--episodes", gen.episodes, "number of episodes")->required()->check(CLI::Range(1, 10000000));
  g->add_option("--seed", gen.seed, "base seed (episode i uses Rng::stream(seed, i))");
  g->add_option("--out", gen.out, "output dataset directory")->required();
  g->add_flag("--frames", gen.frames, "render frames: features from the frame encoder, PNGs stored");
  g->add_option("--threads", gen.threads, "worker threads")->check(CLI::Range(1, 256));
  g->add_option("--max-steps", gen.max_steps, "episode horizon")->check(CLI::Range(1, 10000));
  g->add_option("--effector", gen.effector, "kinematic or motor")->check(CLI::IsMember({"kinematic", "motor"}));
  g->add_option("--substeps", gen.substeps, "physics substeps per control step")->check(CLI::Range(1, 1000));

  clasp::sim::RenderCommand ren;
  auto* r = app.add_subcommand("render", "render one episode to PREFIX.mp4 and a PREFIX.png contact sheet");
  r->add_option("--data", ren.data, "dataset directory")->required()->check(CLI::ExistingDirectory);
  r->add_option("--episode", ren.episode, "episode index")->required();
  r->add_option("--out", ren.out_prefix, "output path prefix")->required();

  std::string stats_dir;
  auto* s = app.add_subcommand("stats", "print dataset statistics");
  s->add_option("--data", stats_dir, "dataset directory")->required()->check(CLI::ExistingDirectory);

  CLI11_PARSE(app, argc, argv);
  try {
    if (*g) clasp::sim::run_generate(gen, std::cout);
    if (*r) clasp::sim::run_render(ren, std::cout);
    if (*s) clasp::sim::run_stats(stats_dir, std::cout);
  } catch (const clasp::Error& e) {
    spdlog::error("{}", e.what());
    return 1;
  } catch (const std::exception& e) {
    spdlog::error("unexpected failure: {}", e.what());
    return 2;
  }
  return 0;
}
