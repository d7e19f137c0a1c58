// The real model adapter with the SHIPPED captioning heads (bundled in
// deploy/data/clasp-default.model): caption requests by behaviour id and by trajectory through the
// service core, and the faults a captioner file can have.
#include "server/clasp_model_adapter.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "common/rng.h"
#include "models/heads/heads.h"
#include "server/service.h"
#include "server/index_store.h"
#include "sim/instructions.h"
#include "tests/server/caption_order.h"

namespace clasp::server {
namespace {

const std::string kModel = std::string(CLASP_SOURCE_DIR) + "/deploy/data/clasp-default.model";
// The shipped model file carries its captioning heads (models/caption save_bundle).
const std::string kHeads = kModel;

api::Trajectory random_trajectory(Rng& rng, uint32_t steps, uint32_t f) {
  api::Trajectory t;
  t.steps = steps;
  t.feature_dim = f;
  for (uint32_t i = 0; i < steps * f; ++i) t.features.push_back(static_cast<float>(rng.normal()));
  for (uint32_t i = 0; i < steps * 2; ++i) t.actions.push_back(static_cast<float>(rng.normal(0, 0.01)));
  return t;
}

// Well-formed: lower-case vocabulary words joined by single spaces, no special or unknown token.
void expect_well_formed(const models::Tokenizer& tok, const std::string& text) {
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text, models::Tokenizer::normalize(text)) << text;
  std::istringstream in(text);
  for (std::string w; in >> w;) EXPECT_NE(tok.id(w), models::Tokenizer::kUnk) << "'" << w << "' in '" << text << "'";
}

struct ShippedHeads : ::testing::Test {
  void SetUp() override {
    if (!std::filesystem::exists(kModel) || !std::filesystem::exists(kHeads))
      GTEST_SKIP() << "no shipped model/heads under deploy/data";
  }
};

TEST_F(ShippedHeads, CaptionsAnIngestedBehaviourByIdAndByTrajectory) {
  ClaspModelAdapter model(kModel, kHeads);
  ASSERT_TRUE(model.can_caption());
  EXPECT_NE(model.version().find("+clasp-default.model@"), std::string::npos) << model.version();
  const auto clasp = models::ClaspModel::load(kModel);
  IndexStore store("Flat", model.embed_dim(), "");
  Service service(model, store, ServiceOptions{});

  Rng rng(7);
  std::vector<uint64_t> ids;
  std::vector<api::Trajectory> trajs;
  for (int i = 0; i < 3; ++i) {
    api::IngestRequest r;
    r.behaviour = random_trajectory(rng, 8 + i, model.feature_dim());
    r.label = "l" + std::to_string(i);
    const auto rep = service.ingest(r);
    ASSERT_TRUE(rep.info.ok()) << rep.info.message;
    ids.push_back(rep.id);
    trajs.push_back(r.behaviour);
  }
  for (size_t i = 0; i < ids.size(); ++i) {
    api::CaptionRequest c;
    c.behaviour_id = ids[i];
    c.beam = 5;
    c.n_best = 3;
    c.max_length = 24;
    const auto by_id = service.caption(c);
    ASSERT_TRUE(by_id.info.ok()) << by_id.info.message;
    ASSERT_EQ(by_id.captions.size(), 3u);
    for (size_t j = 0; j < by_id.captions.size(); ++j) {
      const auto& cap = by_id.captions[j];
      EXPECT_TRUE(std::isfinite(cap.log_prob)) << cap.text;
      EXPECT_LT(cap.log_prob, 0.0f) << cap.text;
      // Heads without a "caption" section: best summed log-probability first (re-ranked heads are
      // covered by ReRankingHeadsServeTheAlignedSpaceOrder).
      if (j > 0 && !model.reranks()) {
        EXPECT_GE(by_id.captions[j - 1].log_prob, cap.log_prob);
      }
      expect_well_formed(clasp.tokenizer(), cap.text);
    }
    // The n-best are distinct hypotheses.
    EXPECT_NE(by_id.captions[0].text, by_id.captions[1].text);
    // By trajectory: the same encoder, so the same embedding and the same captions.
    c.behaviour = trajs[i];
    EXPECT_EQ(service.caption(c).captions, by_id.captions);
  }

  // Lengths: max_length 1 gives one-word captions; a length beyond the LM's positions is capped.
  api::CaptionRequest c;
  c.behaviour_id = ids[0];
  c.beam = 3;
  c.n_best = 2;
  c.max_length = 1;
  const auto one = service.caption(c);
  ASSERT_TRUE(one.info.ok()) << one.info.message;
  for (const auto& cap : one.captions) EXPECT_EQ(cap.text.find(' '), std::string::npos) << cap.text;
  c.max_length = 64;
  EXPECT_TRUE(service.caption(c).info.ok());
  // n_best above the beam is the caller's error (validated before the model runs).
  c.max_length = 24;
  c.n_best = 5;
  c.beam = 2;
  EXPECT_EQ(service.caption(c).info.status, api::Status::kInvalidArgument);
  // A non-finite embedding straight into the adapter is refused.
  api::Embedding bad{std::vector<float>(model.embed_dim(), NAN), std::vector<float>(model.embed_dim(), 1)};
  EXPECT_THROW(model.caption(bad, 5, 3, 24), Error);
  EXPECT_THROW(model.caption({{1, 2}, {1, 1}}, 5, 3, 24), Error);
}

// The "caption" section of the heads decides the order (re-ranking on is the default the heads'
// training config writes). On: the n-best come back ordered by the cosine
// between z and the model's text embedding of each caption (LM weight 0), best first, cut from the
// re-ranked whole beam, so the nearest caption of the beam is served even when the beam's own
// n-best would not put it first. Off (older heads): the beam's n-best by log-probability.
TEST_F(ShippedHeads, ReRankingHeadsServeTheAlignedSpaceOrder) {
  const auto dir = std::filesystem::temp_directory_path() / ("clasp-adapter-rr-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string rr = (dir / "rerank.model").string(), old = (dir / "beam-order.model").string();
  testing::write_caption_order_copy(kModel, rr, true, 0.0);
  testing::write_caption_order_copy(kModel, old, false);
  const std::string wf = (dir / "well-formed-first.model").string();
  testing::write_caption_order_copy(kModel, wf, true, 0.0, true);
  ClaspModelAdapter plain(old, old), model(rr, rr), grammar_first(wf, wf);
  EXPECT_TRUE(model.reranks());
  EXPECT_FALSE(plain.reranks());
  EXPECT_EQ(ClaspModelAdapter(kModel, kHeads).reranks(), heads::Heads::load(kHeads).config.caption.enabled);
  const auto clasp = models::ClaspModel::load(kModel);
  auto cos_to = [&](const api::Embedding& z, const std::string& text) {
    const auto e = clasp.encode_text(text).mean;
    double dot = 0, nz = 0, ne = 0;
    for (size_t i = 0; i < e.size(); ++i) {
      dot += double(z.mean[i]) * e[i];
      nz += double(z.mean[i]) * z.mean[i];
      ne += double(e[i]) * e[i];
    }
    return dot / std::sqrt(nz * ne);
  };
  Rng rng(21);
  int differs = 0;
  for (int i = 0; i < 8; ++i) {
    const auto t = random_trajectory(rng, 8 + i, model.feature_dim());
    const auto z = model.encode_behaviour(t.features, t.actions, t.steps);
    const auto served = model.caption(z, 5, 3, 24);
    const auto whole = model.caption(z, 5, 5, 24);
    ASSERT_EQ(served.size(), 3u);
    ASSERT_EQ(whole.size(), 5u);
    for (size_t j = 0; j < served.size(); ++j) {
      EXPECT_EQ(served[j], whole[j]);  // the n-best are cut from the re-ranked whole beam
      EXPECT_LT(served[j].log_prob, 0.0f);
      expect_well_formed(clasp.tokenizer(), served[j].text);
    }
    for (size_t j = 1; j < whole.size(); ++j)
      EXPECT_GE(cos_to(z, whole[j - 1].text) + 1e-5, cos_to(z, whole[j].text)) << whole[j].text;
    // The beam's own n-best (the older order) hold no caption nearer to z than the one served.
    const auto beam_order = plain.caption(z, 5, 3, 24);
    for (size_t j = 1; j < beam_order.size(); ++j) EXPECT_GE(beam_order[j - 1].log_prob, beam_order[j].log_prob);
    for (const auto& c : beam_order) EXPECT_GE(cos_to(z, served[0].text) + 1e-5, cos_to(z, c.text)) << c.text;
    differs += served[0].text != beam_order[0].text;
  }
  EXPECT_GT(differs, 0) << "re-ranking never changed the served caption";
  // Well-formed first: the same re-ranked whole beam, instructions of the grammar ahead of the
  // rest, each group in the re-ranked order (beam 8, so that some beam ranks a non-instruction
  // above an instruction).
  int moved = 0;
  for (int i = 0; i < 32; ++i) {
    const auto t = random_trajectory(rng, 8 + i % 16, model.feature_dim());
    const auto z = model.encode_behaviour(t.features, t.actions, t.steps);
    const auto whole = model.caption(z, 8, 8, 24);
    std::vector<api::Caption> want;
    for (const bool parses : {true, false})
      for (const auto& c : whole)
        if (sim::parse_instruction(c.text).has_value() == parses) want.push_back(c);
    EXPECT_EQ(grammar_first.caption(z, 8, 8, 24), want);
    moved += !(want == whole);
  }
  EXPECT_GT(moved, 0) << "no beam ranked a sentence outside the grammar above an instruction";
  std::filesystem::remove_all(dir);
}

TEST_F(ShippedHeads, WithoutACaptionerTheServiceAnswersUnsupported) {
  ClaspModelAdapter model(kModel);
  EXPECT_FALSE(model.can_caption());
  IndexStore store("Flat", model.embed_dim(), "");
  Service service(model, store, ServiceOptions{});
  Rng rng(3);
  api::CaptionRequest c;
  c.behaviour = random_trajectory(rng, 5, model.feature_dim());
  EXPECT_EQ(service.caption(c).info.status, api::Status::kUnsupported);
}

TEST_F(ShippedHeads, BadCaptionerFilesAreRefusedWithAnError) {
  EXPECT_THROW(ClaspModelAdapter(kModel, "/nonexistent/heads.aux"), Error);
  // A truncated copy and a file without heads.
  const auto dir = std::filesystem::temp_directory_path() / ("clasp-adapter-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string cut = (dir / "cut.aux").string();
  {
    std::ifstream in(kHeads, std::ios::binary);
    std::vector<char> bytes(std::filesystem::file_size(kHeads) / 2);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  EXPECT_THROW(ClaspModelAdapter(kModel, cut), Error);
  // A model file without heads is no captioner.
  const std::string plain = (dir / "plain.model").string();
  models::ClaspModel::load(kModel).save(plain);
  EXPECT_THROW(ClaspModelAdapter(kModel, plain), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace clasp::server
