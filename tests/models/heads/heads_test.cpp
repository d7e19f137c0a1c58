// The heads bundle (models/heads/heads.h) on a tiny untrained CLASP model: train (few steps),
// save and load, as a file and bundled into the model file, then caption and generate.
#include "tests/models/heads/tiny_heads.h"

namespace clasp::heads {
using namespace clasp::caption;
using namespace clasp::experiments;
using namespace clasp::heads;
namespace {
TEST(Heads, TrainSaveLoadEvaluate) {
  const Fixture f = make_fixture();
  const auto eps = heads::encode_episodes(f.model, f.data);
  ASSERT_EQ(eps.size(), f.data.episodes.size());
  std::vector<std::vector<int>> corpus;
  for (const auto& e : f.data.episodes)
    for (const auto& p : e.phrasings) corpus.push_back(f.model.tokenizer().encode(p, false, false));
  heads::TrainStats st;
  heads::Heads h = heads::train_heads(tiny_config(), f.model, eps, corpus, &st, false);
  EXPECT_LT(st.lm_loss, st.lm_loss_first);
  EXPECT_LT(st.caption_loss, st.caption_loss_first);
  EXPECT_LT(st.prior_nll, st.prior_nll_first);
  EXPECT_LT(st.policy_loss, st.policy_loss_first);

  const std::string path = std::string(CLASP_BINARY_DIR) + "/aux_test.model";
  h.save(path);
  const heads::Heads back = heads::Heads::load(path);
  auto a = h.params();
  auto b = const_cast<heads::Heads&>(back).params();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i]->value, b[i]->value) << a[i]->name;

  const auto ce = evaluate_captions(f.model, back, f.data, 2, 12);
  EXPECT_EQ(ce.episodes, static_cast<int>(f.data.episodes.size()));
  EXPECT_LE(ce.correct, ce.well_formed);
  ASSERT_EQ(ce.examples.size(), f.data.episodes.size());
  EXPECT_EQ(ce.examples[0].truth, f.data.episodes[0].instruction);
  // in_beam: the whole beam is looked at, so a right caption is always in it.
  int in_beam = 0;
  for (const auto& ex : ce.examples) {
    if (ex.correct) EXPECT_TRUE(ex.in_beam) << ex.caption;
    in_beam += ex.in_beam;
  }
  EXPECT_EQ(ce.in_beam, in_beam);
  EXPECT_DOUBLE_EQ(ce.to_json()["in_beam"].get<double>(), ce.share(in_beam));
  // Retrieved phrasings join the beam only under re-ranking (they need the aligned space's judge).
  CaptionOptions with_retrieved;
  with_retrieved.beam = 2;
  with_retrieved.max_length = 12;
  with_retrieved.retrieved = 4;
  EXPECT_THROW(evaluate_captions(f.model, back, f.data, with_retrieved), Error);
  with_retrieved.rerank_lm_weight = 0.5;
  const auto cr = evaluate_captions(f.model, back, f.data, with_retrieved);
  EXPECT_EQ(cr.episodes, ce.episodes);
  with_retrieved.project_temperature = 0.1;
  EXPECT_THROW(evaluate_captions(f.model, back, f.data, with_retrieved), Error);

  for (const char* mode : {"random", "text", "prior", "demonstrator"}) {
    GenerationOptions o;
    o.mode = parse_generation_mode(mode);
    o.episodes = 5;
    o.horizon = 15;
    const auto g = evaluate_generation(&f.model, &back, o);
    EXPECT_EQ(g.episodes, 5) << mode;
    EXPECT_LE(g.useful, 5);
    int fam = 0;
    for (int n : g.family_episodes) fam += n;
    EXPECT_EQ(fam, 5);
    // Same options, same numbers.
    const auto again = evaluate_generation(&f.model, &back, o);
    EXPECT_EQ(again.useful, g.useful) << mode;
    EXPECT_EQ(again.success, g.success) << mode;
  }
  GenerationOptions o;
  o.mode = GenerationMode::kText;
  EXPECT_THROW(evaluate_generation(nullptr, nullptr, o), Error);
  EXPECT_THROW(parse_generation_mode("dance"), Error);

  // A truncated file and a foreign file are refused with a clear error.
  {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream out(path + ".cut", std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  EXPECT_THROW(heads::Heads::load(path + ".cut"), Error);
  f.model.save(path + ".clasp");
  EXPECT_THROW(heads::Heads::load(path + ".clasp"), Error);
  std::remove((path + ".cut").c_str());
  std::remove((path + ".clasp").c_str());
  std::remove(path.c_str());
}


}  // namespace
}  // namespace clasp::heads
