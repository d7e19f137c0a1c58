// The SHIPPED heads (deploy/data/clasp-default.model) must reach quality floors on data no training
// or evaluation run used: captions of freshly generated `unseen` behaviours (seed 515151; the
// training data is seed 1001, the results tables unseen seed 2002, the retrieval floor 424242) in
// the daemon's order, and text-conditioned and prior-driven generation on fresh unseen layouts at
// the paper-comparable horizon of 25 steps.
#include <gtest/gtest.h>

#include <utility>

#include "experiments/caption_eval.h"
#include "experiments/generation_eval.h"
#include "experiments/imitation_eval.h"
#include "sim/generate.h"

namespace clasp::heads {
using namespace clasp::experiments;
using namespace clasp::caption;  // the heads' nets and decoding
namespace {

const std::string kModel = std::string(CLASP_SOURCE_DIR) + "/deploy/data/clasp-default.model";

TEST(ShippedHeads, CaptionFloorOnFreshUnseenBehaviours) {
  const auto model = models::ClaspModel::load(kModel);
  const auto heads = heads::Heads::load(kModel);
  sim::GenerateConfig g;
  g.split = sim::Split::kUnseen;
  g.episodes = 100;
  g.seed = 515151;
  g.threads = 2;
  const sim::Dataset data = sim::generate_dataset(g, [] { return sim::make_true_state_features(); });
  CaptionOptions o;  // the daemon's order: re-ranked in the aligned space, instructions first
  ASSERT_TRUE(heads.config.caption.enabled);
  o.rerank_lm_weight = heads.config.caption.lm_weight;
  o.well_formed_first = heads.config.caption.well_formed_first;
  const CaptionEval ev = evaluate_captions(model, heads, data, o);
  // Measured here 51 % exact, 73 % describing, 100 % well-formed, and 51.0 / 68.7 /
  // 99.7 % on the 300 episodes of seed 424242 (docs/notebook.md); chance: 1 label in 1224 exact,
  // 0.45 % describing.
  EXPECT_GT(ev.accuracy(), 0.30) << ev.to_json(0).dump();
  EXPECT_GT(ev.share(ev.describes), 0.50) << ev.to_json(0).dump();
  EXPECT_GT(ev.well_formed_share(), 0.90) << ev.to_json(0).dump();
}

TEST(ShippedHeads, GenerationFloorOnFreshUnseenLayouts) {
  const auto model = models::ClaspModel::load(kModel);
  const auto heads = heads::Heads::load(kModel);
  // Measured here 86 % (text) and 93 % (prior) useful, 89.6 / 92.3 % over 900
  // layouts (docs/notebook.md, Table III (B)); random exploration: 27.9 %.
  for (const auto& [mode, floor] : {std::pair{GenerationMode::kText, 0.70},
                                    std::pair{GenerationMode::kPrior, 0.80}}) {
    GenerationOptions o;
    o.mode = mode;
    o.episodes = 100;
    o.seed = 515151;
    o.horizon = 25;
    const GenerationEval ev = evaluate_generation(&model, &heads, o);
    EXPECT_GT(ev.useful_rate(), floor) << ev.to_json().dump();
  }
}

}  // namespace
}  // namespace clasp::heads
