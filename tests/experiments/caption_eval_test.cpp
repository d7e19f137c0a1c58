// The captioner's evaluation (experiments/caption_eval.h) on the tiny fixture.
#include "tests/models/heads/tiny_heads.h"

namespace clasp::experiments {
using namespace clasp::caption;
using namespace clasp::experiments;
using namespace clasp::heads;
namespace {
TEST(CaptionEval, RetrievedCaptionsAreGrammarPhrasings) {
  const Fixture f = make_fixture();
  const CaptionEval a = retrieve_captions(f.model, f.data), b = retrieve_captions(f.model, f.data);
  EXPECT_EQ(a.episodes, static_cast<int>(f.data.episodes.size()));
  EXPECT_GE(a.well_formed_share(), 0.9);
  int describes = 0;
  double uniform = 0;
  for (size_t i = 0; i < a.examples.size(); ++i) {
    const auto& ex = a.examples[i];
    const auto& e = f.data.episodes[i];
    EXPECT_EQ(ex.caption, b.examples[i].caption);
    // "Describes" is the oracle's verdict on the caption's own label for this episode; an exact
    // label on a successful demonstration always describes it.
    const auto label = sim::parse_instruction(ex.caption);
    EXPECT_EQ(ex.describes, label && sim::label_describes(*label, e)) << ex.caption;
    if (ex.correct && e.success) {
      EXPECT_TRUE(ex.describes) << ex.caption;
    }
    if (e.success) {
      EXPECT_GT(ex.chance_describes(), 0.0);  // its own label at least
    }
    EXPECT_LT(ex.chance_describes(), 0.05);
    EXPECT_EQ(ex.describing_labels, static_cast<int>(sim::describing_labels(e).size()));
    EXPECT_EQ(ex.truth_label, e.label.key());
    EXPECT_EQ(ex.caption_label, label ? label->key() : "");
    uniform += ex.describing_labels ? 1.0 / ex.describing_labels : 0.0;
    describes += ex.describes;
  }
  EXPECT_EQ(a.describes, describes);
  // A mean of 1 / k over episodes with k >= 1 describing labels (the fixture has successes).
  EXPECT_NEAR(a.uniform_describer_exact(), uniform / a.episodes, 1e-12);
  EXPECT_GT(a.uniform_describer_exact(), 0.0);
  EXPECT_LE(a.uniform_describer_exact(), 1.0);
  int held_out = 0;
  for (const auto& e : f.data.episodes) held_out += sim::label_held_out(e.label);
  const auto groups = a.by_subgroup();
  int grouped = 0;
  for (const auto& [name, g] : groups.items()) grouped += g["episodes"].get<int>();
  EXPECT_EQ(grouped, a.episodes);
  if (held_out == 0) {
    EXPECT_FALSE(groups.contains("held_out_label"));
  } else {
    EXPECT_EQ(groups["held_out_label"]["episodes"].get<int>(), held_out);
  }
  EXPECT_EQ(a.to_json()["describes"].get<double>(), a.share(describes));
  EXPECT_THROW(retrieve_captions(f.model, sim::Dataset{}), Error);
}

// The per-half figures count each example once, in its own half.
TEST(CaptionEval, CaptionEvalSplitsByHeldOutLabel) {
  CaptionEval ev;
  CaptionExample right_held_out, wrong_held_out, described_seen;
  right_held_out.held_out_label = wrong_held_out.held_out_label = true;
  right_held_out.correct = right_held_out.describes = true;
  described_seen.describes = true;
  for (const auto& e : {right_held_out, wrong_held_out, described_seen}) ev.add(e);
  const auto g = ev.to_json()["by_subgroup"];
  EXPECT_EQ(g["held_out_label"]["episodes"], 2);
  EXPECT_DOUBLE_EQ(g["held_out_label"]["accuracy"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(g["held_out_label"]["describes"].get<double>(), 0.5);
  EXPECT_EQ(g["seen_label"]["episodes"], 1);
  EXPECT_DOUBLE_EQ(g["seen_label"]["accuracy"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(g["seen_label"]["describes"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(ev.share(ev.describes), 2.0 / 3.0);
}

// Heads without a done head (every file before it) load, run to the horizon under --stop auto
// and refuse --stop done; bad done settings are refused; joint training refuses the head.

}  // namespace
}  // namespace clasp::experiments
