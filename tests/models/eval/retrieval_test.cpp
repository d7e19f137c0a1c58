// Retrieval metrics on hand-built embeddings with known answers.
#include "models/eval/retrieval.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace clasp::models {
namespace {

using sim::SemanticLabel;
using sim::TaskFamily;

GaussianEmbedding emb(std::vector<float> mean, float sigma) {
  return {mean, std::vector<float>(mean.size(), sigma)};
}

// Block indices (sim::kBlocks): 0 red moon, 1 red pentagon, 3 blue cube, 5 green star.
// One split item; the default instruction holds no held-out word.
void add_item(SplitEmbeddings& e, std::vector<float> text, std::vector<float> behaviour,
              SemanticLabel l, std::string instruction = "push the block") {
  e.text.push_back(emb(std::move(text), 0.1f));
  e.behaviour.push_back(emb(std::move(behaviour), 0.1f));
  e.labels.push_back(std::move(l));
  e.instructions.push_back(std::move(instruction));
}

TEST(Retrieval, PerfectAndSemanticOnlyMatches) {
  SplitEmbeddings e;
  // Items 0 and 1 share a label and a behaviour direction; texts 0/1 are swapped, so strict
  // hits fail for them but semantic hits succeed. Item 2 is unique and right.
  const SemanticLabel a = SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 2);
  add_item(e, {0, 1, 0}, {1, 0, 0}, a);
  add_item(e, {1, 0, 0}, {0, 1, 0}, a);
  add_item(e, {0, 0, 1}, {0, 0, 1}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 4));
  RetrievalOptions o;
  o.gallery = 0;
  const auto r = evaluate_retrieval(e, o);
  EXPECT_EQ(r.gallery, 3);
  EXPECT_NEAR(r.text_to_behaviour_strict.r1, 100.0 / 3, 1e-9);
  EXPECT_NEAR(r.text_to_behaviour_semantic.r1, 100.0, 1e-9);
  EXPECT_NEAR(r.text_to_behaviour_strict.r5, 100.0, 1e-9);
  EXPECT_NEAR(r.behaviour_to_text_strict.r1, 100.0 / 3, 1e-9);
}

TEST(Retrieval, NamesTheLabelsMissedAtRankFive) {
  // Items 0-5: text i = behaviour i = e_i, right. Item 6: its text points equally at behaviours
  // 0-5 and away from its own, and its behaviour (e_6) scores 0 with every text, so it loses
  // the tie-break to all six: both of its queries rank their partner 7th.
  SplitEmbeddings e;
  for (int i = 0; i < 6; ++i) {
    std::vector<float> v(7, 0.0f);
    v[i] = 1.0f;
    add_item(e, v, v, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, i + 1));
  }
  std::vector<float> spread(7, 0.4f), own(7, 0.0f);
  spread[6] = 0.0f;
  own[6] = 1.0f;
  const SemanticLabel odd = SemanticLabel::make(TaskFamily::kSeparateBlocks, 3);
  add_item(e, spread, own, odd);
  RetrievalOptions o;
  o.gallery = 0;
  const auto r = evaluate_retrieval(e, o);
  EXPECT_NEAR(r.text_to_behaviour_strict.r5, 600.0 / 7, 1e-9);
  ASSERT_EQ(r.text_to_behaviour_r5_misses.size(), 1u);
  EXPECT_EQ(r.text_to_behaviour_r5_misses[0].first, odd.key());
  EXPECT_EQ(r.text_to_behaviour_r5_misses[0].second, 1);
  ASSERT_EQ(r.behaviour_to_text_r5_misses.size(), 1u);
  EXPECT_EQ(r.behaviour_to_text_r5_misses[0].first, odd.key());
  EXPECT_EQ(r.to_json()["behaviour_to_text"]["r5_misses"][0]["queries"], 1);
}

TEST(Retrieval, CsdPenalisesUncertainCandidates) {
  // Two candidates equally close in mean; CSD prefers the confident one, ip cannot tell.
  SplitEmbeddings e;
  add_item(e, {1, 0}, {1, 0}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 2));
  add_item(e, {1, 0}, {1, 0}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 4));
  e.text[0].sigma = e.text[1].sigma = e.behaviour[0].sigma = {0.01f, 0.01f};
  e.behaviour[1].sigma = {1.0f, 1.0f};
  RetrievalOptions o;
  o.gallery = 0;
  o.score = RetrievalScore::kCsd;
  const auto r = evaluate_retrieval(e, o);
  EXPECT_NEAR(r.text_to_behaviour_strict.r1, 50.0, 1e-9);  // both texts pick behaviour 0
  EXPECT_THROW(parse_score("cosine"), Error);
}

TEST(Retrieval, TopOneFieldAgreement) {
  // Text 0 retrieves behaviour 1: same family and block, other target. Text 1 retrieves
  // behaviour 2: other family, same block, other target. Text 2 is right.
  SplitEmbeddings e;
  add_item(e, {0, 1, 0}, {1, 0, 0}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 3));
  add_item(e, {0, 0, 1}, {0, 1, 0}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 5));
  add_item(e, {0, 0, 1}, {0, 0, 1}, SemanticLabel::make(TaskFamily::kBlockToRelativeLocation, 0, -1, "left"));
  RetrievalOptions o;
  o.gallery = 0;
  const auto r = evaluate_retrieval(e, o);
  EXPECT_NEAR(r.text_to_behaviour_fields.family, 200.0 / 3, 1e-9);
  EXPECT_NEAR(r.text_to_behaviour_fields.block, 100.0, 1e-9);
  EXPECT_NEAR(r.text_to_behaviour_fields.target, 100.0 / 3, 1e-9);
}

TEST(Retrieval, BreakdownBySubgroupAndFamily) {
  // Item 0: held-out label (block2block pushing the red pentagon), right both ways.
  // Item 1: seen label, held-out word "slide": its text points at behaviour 2 (wrong).
  // Item 2: seen label and phrasing (block2absolutelocation), right both ways.
  // Item 3: seen label and phrasing (block2block), its behaviour points at text 1 (wrong).
  SplitEmbeddings e;
  add_item(e, {1, 0, 0, 0}, {1, 0, 0, 0}, SemanticLabel::make(TaskFamily::kBlockToBlock, 1, 0));
  add_item(e, {0, 0, 1, 0}, {0, 1, 0, 0}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 2),
           "slide the red moon to the blue moon");
  add_item(e, {0, 0, 1, 0}, {0, 0, 1, 0},
           SemanticLabel::make(TaskFamily::kBlockToAbsoluteLocation, 0, -1, "top_left"));
  add_item(e, {0, 0, 0, 1}, {0, 0.9f, 0, 0.1f}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 4));
  RetrievalOptions o;
  o.gallery = 0;
  const auto r = evaluate_retrieval(e, o);
  ASSERT_EQ(r.by_subgroup.size(), 3u);
  EXPECT_EQ(r.by_subgroup[0].name, "held_out_label");
  EXPECT_EQ(r.by_subgroup[0].items, 1);
  EXPECT_NEAR(r.by_subgroup[0].text_to_behaviour_strict, 100.0, 1e-9);
  EXPECT_NEAR(r.by_subgroup[0].behaviour_to_text_strict, 100.0, 1e-9);
  EXPECT_EQ(r.by_subgroup[1].name, "held_out_phrasing");
  // Text 1 scores behaviour 2 highest (wrong); behaviour 1 scores every text 0 and the tie goes
  // to the lowest index, text 0 (wrong).
  EXPECT_NEAR(r.by_subgroup[1].text_to_behaviour_strict, 0.0, 1e-9);
  EXPECT_NEAR(r.by_subgroup[1].behaviour_to_text_strict, 0.0, 1e-9);
  EXPECT_EQ(r.by_subgroup[2].name, "seen");
  EXPECT_EQ(r.by_subgroup[2].items, 2);
  // Text 2 -> behaviour 2 (right); text 3 -> behaviour 3 (0.1, beats 0) right. Behaviour 2 ->
  // text 1 or 2 (tie at 1, broken towards the lower index: text 1, wrong); behaviour 3 -> text 3
  // (0.1 vs 0): right.
  EXPECT_NEAR(r.by_subgroup[2].text_to_behaviour_strict, 100.0, 1e-9);
  EXPECT_NEAR(r.by_subgroup[2].behaviour_to_text_strict, 50.0, 1e-9);
  ASSERT_EQ(r.by_family.size(), 2u);
  EXPECT_EQ(r.by_family[0].name, "block2block");
  EXPECT_EQ(r.by_family[0].items, 3);
  EXPECT_NEAR(r.by_family[0].text_to_behaviour_strict, 200.0 / 3, 1e-9);
  EXPECT_EQ(r.by_family[1].name, "block2absolutelocation");
  EXPECT_NEAR(r.by_family[1].behaviour_to_text_strict, 0.0, 1e-9);
  const nlohmann::json j = r.to_json();
  EXPECT_EQ(j["by_subgroup"]["seen"]["items"], 2);
  EXPECT_NEAR(j["by_family"]["block2block"]["text_to_behaviour"]["strict_R@1"].get<double>(),
              200.0 / 3, 1e-9);
}

TEST(Retrieval, MismatchedInputsAreRefused) {
  SplitEmbeddings e;
  add_item(e, {1, 0}, {1, 0}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 2));
  add_item(e, {0, 1}, {0, 1}, SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 4));
  e.instructions.pop_back();
  EXPECT_THROW(evaluate_retrieval(e, RetrievalOptions{}), Error);
}

TEST(Retrieval, RandomGalleriesNearChance) {
  SplitEmbeddings e;
  Rng rng(3);
  for (int i = 0; i < 300; ++i) {
    std::vector<float> a(8), b(8);
    for (auto& v : a) v = static_cast<float>(rng.normal());
    for (auto& v : b) v = static_cast<float>(rng.normal());
    // Distinct labels: family x pushed block x location index.
    add_item(e, a, b,
             SemanticLabel::make(TaskFamily(i % sim::kNumTaskFamilies), (i / 5) % 8, -1, std::to_string(i)));
  }
  RetrievalOptions o;
  o.gallery = 15;
  o.galleries = 400;
  const auto r = evaluate_retrieval(e, o);
  EXPECT_NEAR(r.text_to_behaviour_strict.r1, 100.0 / 15, 2.0);
  EXPECT_NEAR(r.behaviour_to_text_strict.r5, 100.0 * 5 / 15, 3.0);
  EXPECT_EQ(r.text_to_behaviour_strict.r10, r.text_to_behaviour_semantic.r10);
}

}  // namespace
}  // namespace clasp::models
