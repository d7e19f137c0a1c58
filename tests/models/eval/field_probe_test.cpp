// The k-NN field probe on hand-built embeddings: each tower's vote reads the fields its geometry
// carries, per unseen subgroup.
#include "models/eval/field_probe.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace clasp::models {
namespace {

using sim::SemanticLabel;
using sim::TaskFamily;

void add(SplitEmbeddings& e, std::vector<float> text, std::vector<float> behaviour,
         SemanticLabel l) {
  e.text.push_back({text, std::vector<float>(text.size(), 0.1f)});
  e.behaviour.push_back({behaviour, std::vector<float>(behaviour.size(), 0.1f)});
  e.labels.push_back(std::move(l));
  e.instructions.push_back("push the block");
}

TEST(FieldProbe, EachTowerReadsTheFieldsItsGeometryCarries) {
  // References (block2block): text direction = anchor (2 or 4); behaviour direction = pushed
  // block (0 or 5), with no anchor information.
  SplitEmbeddings ref;
  add(ref, {1, 0}, {1, 0}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 2));
  add(ref, {0, 1}, {1, 0}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 4));
  add(ref, {1, 0}, {0, 1}, SemanticLabel::make(TaskFamily::kBlockToBlock, 5, 2));
  add(ref, {0, 1}, {0, 1}, SemanticLabel::make(TaskFamily::kBlockToBlock, 5, 4));
  // Test: a held-out label (pushed red pentagon = block 1 in block2block) with anchor 4, whose
  // text points at anchor 4 and behaviour at pushed block 5.
  SplitEmbeddings test;
  add(test, {0, 1}, {0, 1}, SemanticLabel::make(TaskFamily::kBlockToBlock, 1, 4));
  const FieldProbe p = probe_fields(ref, test, 2);
  ASSERT_EQ(p.rows.size(), 4u);  // one subgroup, four probes
  const FieldProbeRow &tt = p.rows[0], &bb = p.rows[1];
  EXPECT_EQ(tt.probe, "text->text");
  EXPECT_EQ(tt.subgroup, "held_out_label");
  EXPECT_EQ(tt.items, 1);
  EXPECT_DOUBLE_EQ(tt.family, 100.0);
  EXPECT_DOUBLE_EQ(tt.target, 100.0);  // both text neighbours have anchor 4
  EXPECT_DOUBLE_EQ(tt.block, 0.0);     // no reference pushes block 1
  EXPECT_EQ(bb.probe, "behaviour->behaviour");
  // Behaviour neighbours: refs 2 and 3 (block 5, anchors 2 and 4 tie; the nearer-sum tie-break
  // sees equal cosines, so the map's first key, anchor 2, wins): target wrong.
  EXPECT_DOUBLE_EQ(bb.target, 0.0);
  EXPECT_EQ(p.rows[2].probe, "behaviour->text");
  EXPECT_DOUBLE_EQ(p.rows[2].target, 100.0);  // behaviour (0,1) against texts: refs 1 and 3
  const nlohmann::json j = p.to_json();
  EXPECT_EQ(j["k"], 2);
  EXPECT_EQ(j["rows"].size(), 4u);
}

TEST(FieldProbe, BadInputIsRefused) {
  SplitEmbeddings ref, test;
  add(ref, {1, 0}, {1, 0}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 2));
  add(test, {1, 0}, {1, 0}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 2));
  EXPECT_THROW(probe_fields(ref, test, 2), Error);  // k > references
  EXPECT_THROW(probe_fields(ref, SplitEmbeddings{}, 1), Error);
  SplitEmbeddings wide;
  add(wide, {1, 0, 0}, {1, 0, 0}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 2));
  EXPECT_THROW(probe_fields(ref, wide, 1), Error);
}

}  // namespace
}  // namespace clasp::models
