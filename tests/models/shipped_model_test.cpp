// The SHIPPED model (deploy/data/clasp-default.model) must reach a retrieval floor on freshly
// generated `unseen` episodes, from a seed no training or evaluation run used (training data:
// seed 1001; the results table: unseen seed 2002; here: 424242).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "models/eval/retrieval.h"
#include "sim/generate.h"

namespace clasp::models {
namespace {

constexpr double kFloorR1 = 70.0;  // measured 87.7 (t->b) / 87.5 (b->t) here
constexpr double kFloorR5 = 95.0;  // measured 99.1 (semantic R@5)

TEST(ShippedModel, RetrievalFloorOnFreshUnseenEpisodes) {
  const ClaspModel model = ClaspModel::load(std::string(CLASP_SOURCE_DIR) +
                                            "/deploy/data/clasp-default.model");
  sim::GenerateConfig g;
  g.split = sim::Split::kUnseen;
  g.episodes = 150;
  g.seed = 424242;
  g.threads = 2;
  const sim::Dataset data = sim::generate_dataset(g, [] { return sim::make_true_state_features(); });
  RetrievalOptions o;
  o.gallery = 15;
  o.galleries = 100;
  const RetrievalReport r = evaluate_retrieval(embed_split(model, data), o);
  // Chance at gallery 15: R@1 6.7, R@5 33.3. Floors sit well above chance and below the
  // measured figures in docs/notebook.md, so they catch a broken or mismatched model.
  EXPECT_GT(r.text_to_behaviour_strict.r1, kFloorR1) << r.to_json().dump();
  EXPECT_GT(r.behaviour_to_text_strict.r1, kFloorR1) << r.to_json().dump();
  EXPECT_GT(r.text_to_behaviour_semantic.r5, kFloorR5) << r.to_json().dump();
}

}  // namespace
}  // namespace clasp::models
