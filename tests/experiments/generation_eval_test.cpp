// Generation's evaluation (experiments/generation_eval.h): traces against the totals.
#include "tests/models/heads/tiny_heads.h"

namespace clasp::experiments {
using namespace clasp::caption;
using namespace clasp::experiments;
using namespace clasp::heads;
namespace {
TEST(GenerationEval, GenerationTracesMatchTheTotals) {
  const Fixture f = make_fixture();
  heads::HeadsConfig c = tiny_config();
  c.done.enabled = true;
  const heads::Heads h = heads::Heads::create(c, f.model.tokenizer().size(), f.model.embed_dim());
  for (auto mode : {GenerationMode::kText, GenerationMode::kPrior, GenerationMode::kRandom}) {
    std::vector<GenerationTrace> traces;
    GenerationOptions o;
    o.mode = mode;
    o.episodes = 5;
    o.horizon = 12;
    o.traces = &traces;
    const auto ev = evaluate_generation(&f.model, &h, o);
    ASSERT_EQ(traces.size(), 5u);
    int useful = 0, still = 0;
    long steps = 0;
    for (const auto& t : traces) {
      useful += t.useful;
      still += !t.moved;
      steps += t.steps;
      EXPECT_EQ(t.z.empty(), mode == GenerationMode::kRandom);
      if (mode != GenerationMode::kRandom) {
        EXPECT_GE(t.done_p0, 0.0);
        EXPECT_LE(t.done_p0, 1.0);
        EXPECT_GE(t.done_max, t.done_p0 - 1e-6);  // the largest p(done) on the path, s_0 included
        EXPECT_GE(t.reach, 0.0);
      }
      // The path's events: a useful end was useful from some step on; an end with a block off the
      // board had it go off at some step; a behaviour without either has neither recorded.
      if (t.useful) EXPECT_GE(t.useful_step, 0);
      if (t.pushed_off) EXPECT_GE(t.off_step, 0);
      EXPECT_LE(t.useful_step, t.steps);
      EXPECT_LE(t.off_step, t.steps);
    }
    EXPECT_EQ(useful, ev.useful);
    EXPECT_EQ(still, ev.still);
    EXPECT_EQ(steps, ev.steps);
    if (mode == GenerationMode::kText) {
      const auto g = f.model.encode_text(traces[0].instruction);
      for (size_t d = 0; d < g.mean.size(); ++d) EXPECT_FLOAT_EQ(traces[0].z[d], g.mean[d]);
    }
  }
  const PhrasingIndex ix = PhrasingIndex::build(f.model);
  ASSERT_EQ(ix.sentences.size(), ix.labels.size());
  ASSERT_GT(ix.means.rows(), 100);
  const auto [best, cosine] = ix.nearest(ix.means.row(42));
  EXPECT_NEAR(cosine, 1.0, 1e-5);
  EXPECT_NEAR(ix.means.row(best).dot(ix.means.row(42)), 1.0, 1e-5);
  EXPECT_THROW(ix.nearest(models::MatF::Ones(1, 3)), Error);
}


}  // namespace
}  // namespace clasp::experiments
