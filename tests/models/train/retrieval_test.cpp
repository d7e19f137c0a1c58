// Retrieval metrics on hand-built embeddings with known answers.
#include "models/eval/retrieval.h"

#include <gtest/gtest.h>

namespace clasp::models {
namespace {

GaussianEmbedding emb(std::vector<float> mean, float sigma) {
  return {mean, std::vector<float>(mean.size(), sigma)};
}

TEST(Retrieval, PerfectAndSemanticOnlyMatches) {
  SplitEmbeddings e;
  // Items 0 and 1 share a label and a behaviour direction; texts 0/1 are swapped, so strict
  // hits fail for them but semantic hits succeed. Item 2 is unique and right.
  e.behaviour = {emb({1, 0, 0}, 0.1f), emb({0, 1, 0}, 0.1f), emb({0, 0, 1}, 0.1f)};
  e.text = {emb({0, 1, 0}, 0.1f), emb({1, 0, 0}, 0.1f), emb({0, 0, 1}, 0.1f)};
  e.labels = {"a", "a", "b"};
  RetrievalOptions o;
  o.gallery = 0;
  const auto r = evaluate_retrieval(e, o);
  EXPECT_EQ(r.gallery, 3);
  EXPECT_NEAR(r.text_to_behaviour_strict.r1, 100.0 / 3, 1e-9);
  EXPECT_NEAR(r.text_to_behaviour_semantic.r1, 100.0, 1e-9);
  EXPECT_NEAR(r.text_to_behaviour_strict.r5, 100.0, 1e-9);
  EXPECT_NEAR(r.behaviour_to_text_strict.r1, 100.0 / 3, 1e-9);
}

TEST(Retrieval, CsdPenalisesUncertainCandidates) {
  // Two candidates equally close in mean; CSD prefers the confident one, ip cannot tell.
  SplitEmbeddings e;
  e.behaviour = {emb({1, 0}, 0.01f), emb({1, 0}, 1.0f)};
  e.text = {emb({1, 0}, 0.01f), emb({1, 0}, 0.01f)};
  e.labels = {"a", "b"};
  RetrievalOptions o;
  o.gallery = 0;
  o.score = RetrievalScore::kCsd;
  const auto r = evaluate_retrieval(e, o);
  EXPECT_NEAR(r.text_to_behaviour_strict.r1, 50.0, 1e-9);  // both texts pick behaviour 0
  EXPECT_THROW(parse_score("cosine"), Error);
}

TEST(Retrieval, TopOneFieldAgreement) {
  // Text 0 retrieves behaviour 1: same family and block, other target. Text 1 retrieves
  // behaviour 2: other family, same block, no target. Text 2 is right.
  SplitEmbeddings e;
  e.behaviour = {emb({1, 0, 0}, 0.1f), emb({0, 1, 0}, 0.1f), emb({0, 0, 1}, 0.1f)};
  e.text = {emb({0, 1, 0}, 0.1f), emb({0, 0, 1}, 0.1f), emb({0, 0, 1}, 0.1f)};
  e.labels = {"block2block:red_moon:blue_cube", "block2block:red_moon:green_star",
              "block2relativelocation:red_moon:left"};
  RetrievalOptions o;
  o.gallery = 0;
  const auto r = evaluate_retrieval(e, o);
  EXPECT_NEAR(r.text_to_behaviour_fields.family, 200.0 / 3, 1e-9);
  EXPECT_NEAR(r.text_to_behaviour_fields.block, 100.0, 1e-9);
  EXPECT_NEAR(r.text_to_behaviour_fields.target, 100.0 / 3, 1e-9);
}

TEST(Retrieval, RandomGalleriesNearChance) {
  SplitEmbeddings e;
  Rng rng(3);
  for (int i = 0; i < 300; ++i) {
    std::vector<float> a(8), b(8);
    for (auto& v : a) v = static_cast<float>(rng.normal());
    for (auto& v : b) v = static_cast<float>(rng.normal());
    e.text.push_back(emb(a, 0.1f));
    e.behaviour.push_back(emb(b, 0.1f));
    e.labels.push_back(std::to_string(i));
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
