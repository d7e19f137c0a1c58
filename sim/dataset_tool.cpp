#include "sim/dataset_tool.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <filesystem>
#include <iomanip>
#include <ostream>
#include <set>
#include <sstream>

#include "common/error.h"
#include "common/progress.h"
#include "sim/render_features.h"

#ifdef CLASP_HAVE_RENDER
#include <opencv2/imgcodecs.hpp>

#include "sim/render/media.h"
#include "sim/render/renderer.h"
#endif

namespace clasp::sim {
namespace {

void print_family_table(const Dataset& d, std::ostream& log) {
  std::array<int, kNumTaskFamilies> ok{}, n{};
  std::array<long, kNumTaskFamilies> steps{};
  for (const auto& e : d.episodes) {
    const int f = static_cast<int>(e.label.family);
    ok[f] += e.success;
    n[f] += 1;
    steps[f] += e.num_steps();
  }
  log << std::left << std::setw(32) << "family" << std::right << std::setw(9) << "episodes" << std::setw(10)
      << "success" << std::setw(8) << "rate" << std::setw(11) << "mean steps" << "\n";
  int tok = 0, tn = 0;
  for (int f = 0; f < kNumTaskFamilies; ++f) {
    tok += ok[f];
    tn += n[f];
    log << std::left << std::setw(32) << family_name(static_cast<TaskFamily>(f)) << std::right << std::setw(9)
        << n[f] << std::setw(10) << ok[f] << std::setw(8) << std::fixed << std::setprecision(3)
        << (n[f] ? double(ok[f]) / n[f] : 0.0) << std::setw(11) << std::setprecision(1)
        << (n[f] ? double(steps[f]) / n[f] : 0.0) << "\n";
  }
  log << std::left << std::setw(32) << "all" << std::right << std::setw(9) << tn << std::setw(10) << tok
      << std::setw(8) << std::setprecision(3) << (tn ? double(tok) / tn : 0.0) << "\n";
}

}  // namespace

void run_generate(const GenerateCommand& cmd, std::ostream& log) {
  CLASP_CHECK(!cmd.out.empty(), "generate: --out DIR is required");
  CLASP_CHECK(cmd.episodes >= 1, "generate: --episodes must be >= 1");
  GenerateConfig cfg;
  cfg.split = parse_split(cmd.split);
  cfg.episodes = cmd.episodes;
  cfg.seed = cmd.seed;
  cfg.threads = cmd.threads;
  cfg.max_steps = cmd.max_steps;
  cfg.frames = cmd.frames;
  CLASP_CHECK(cmd.effector == "kinematic" || cmd.effector == "motor", "generate: --effector must be kinematic or motor, got '",
              cmd.effector, "'");
  cfg.world.effector = cmd.effector == "motor" ? EffectorMode::kMotor : EffectorMode::kKinematic;
  cfg.world.substeps = cmd.substeps;
  FeatureSourceFactory factory = make_true_state_features;
  if (cmd.frames) {
    CLASP_CHECK_CODE(have_renderer(), ErrorCode::kUnsupported,
                     "generate --frames: this build has no renderer (clasp_render)");
    factory = make_rendered_features;
  }
  ProgressBar bar("generate " + cmd.split, cmd.episodes);
  const Dataset d = generate_dataset(cfg, factory, [&](uint64_t done, uint64_t ok) {
    std::ostringstream s;
    s << "success " << std::fixed << std::setprecision(3) << double(ok) / double(done);
    bar.update(done, s.str());
  });
  bar.finish();
  DatasetInfo info;
  info.seed = cmd.seed;
  info.frames = cmd.frames;
  info.feature_source = cmd.frames ? "frame_encoder" : "true_state";
  save_dataset(cmd.out, d, info);
  log << "wrote " << d.episodes.size() << " " << d.split << " episodes to " << cmd.out << " in " << std::fixed
      << std::setprecision(1) << bar.elapsed_seconds() << " s\n";
  print_family_table(d, log);
}

void run_render(const RenderCommand& cmd, std::ostream& log) {
#ifdef CLASP_HAVE_RENDER
  CLASP_CHECK(!cmd.out_prefix.empty(), "render: --out PREFIX is required");
  const Dataset d = load_dataset(cmd.data);
  CLASP_CHECK_CODE(cmd.episode < d.episodes.size(), ErrorCode::kNotFound, "render: episode ", cmd.episode,
                   " out of range (dataset has ", d.episodes.size(), ")");
  const Episode& e = d.episodes[cmd.episode];
  std::vector<cv::Mat> frames;
  if (!e.frames.empty()) {
    for (const auto& png : e.frames) {
      cv::Mat m = cv::imdecode(png, cv::IMREAD_COLOR);
      CLASP_CHECK_CODE(!m.empty(), ErrorCode::kCorrupt, cmd.data, ": episode ", cmd.episode, " has an undecodable frame");
      frames.push_back(m);
    }
  } else {
    render::Renderer renderer;
    for (const auto& s : e.states) {
      cv::Mat m;
      renderer.render(s, m);
      frames.push_back(m.clone());
    }
  }
  const auto parent = std::filesystem::path(cmd.out_prefix).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  std::vector<cv::Mat> captioned;
  for (const auto& f : frames) {
    cv::Mat c = f.clone();
    render::draw_caption(c, e.instruction);
    captioned.push_back(c);
  }
  render::write_clip(captioned, cmd.out_prefix + ".mp4", kControlHz);
  std::vector<cv::Mat> picks;
  const int k = std::max(1, std::min<int>(cmd.sheet_frames, static_cast<int>(frames.size())));
  for (int i = 0; i < k; ++i) {
    const size_t t = k == 1 ? 0 : (frames.size() - 1) * static_cast<size_t>(i) / static_cast<size_t>(k - 1);
    picks.push_back(frames[t]);
  }
  const std::string title = "\"" + e.instruction + "\"  [" + std::string(family_name(e.label.family)) + ", " +
                            (e.success ? "success" : "failure") + ", " + std::to_string(e.num_steps()) + " steps]";
  render::write_image(render::contact_sheet(picks, 4, title), cmd.out_prefix + ".png");
  log << "wrote " << cmd.out_prefix << ".mp4 (" << frames.size() << " frames) and " << cmd.out_prefix << ".png\n";
#else
  CLASP_CHECK_CODE(false, ErrorCode::kUnsupported, "render: this build has no renderer (clasp_render)");
#endif
}

void run_stats(const std::string& dir, std::ostream& log) {
  const Dataset d = load_dataset(dir);
  std::set<std::string> labels, instructions;
  size_t phrasings = 0, frames = 0, steps = 0, off_board = 0;
  // Successes whose pushed block ends off the board: the task's predicate holds, yet the state
  // vector reads the block as gone (visible 0), so the behaviour shows no end position.
  size_t success_pushed_off = 0;
  double max_jump = 0;  // metres a block moved in one control step
  for (const auto& e : d.episodes) {
    for (size_t t = 1; t < e.states.size(); ++t)
      for (int b = 0; b < kNumBlocks; ++b) {
        const Vec2 p = e.states[t].blocks[b].position, q = e.states[t - 1].blocks[b].position;
        max_jump = std::max(max_jump, std::hypot(p.x - q.x, p.y - q.y));
      }
    for (const auto& b : e.states.back().blocks) off_board += !on_board(b.position);
    success_pushed_off += e.success && e.label.block >= 0 && !on_board(e.states.back().blocks[e.label.block].position);
    labels.insert(e.label.key());
    instructions.insert(e.instruction);
    phrasings += e.phrasings.size();
    frames += e.frames.size();
    steps += e.actions.size();
  }
  log << "dataset " << dir << ": split " << d.split << ", " << d.episodes.size() << " episodes, " << steps
      << " steps, " << labels.size() << " distinct labels, " << instructions.size() << " distinct instructions, "
      << std::fixed << std::setprecision(1) << (d.episodes.empty() ? 0.0 : double(phrasings) / d.episodes.size())
      << " phrasings per episode, feature dim " << (d.episodes.empty() ? 0 : d.episodes[0].feature_dim) << ", "
      << frames << " stored frames\n";
  log << "largest block displacement in one step: " << std::setprecision(4) << max_jump << " m; blocks off the board at "
      << "episode end: " << off_board << " of " << d.episodes.size() * kNumBlocks
      << "; successes whose pushed block ends off the board: " << success_pushed_off << "\n";
  print_family_table(d, log);
}

}  // namespace clasp::sim
