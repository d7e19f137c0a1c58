// The captioner's training stages on a frozen encoder (models/heads/caption_training.h).
#include "tests/models/heads/tiny_heads.h"

namespace clasp::heads {
using namespace clasp::caption;
using namespace clasp::experiments;
using namespace clasp::heads;
namespace {
TEST(CaptionTraining, CaptionHeadTrainsOnTextEmbeddings) {
  const Fixture f = make_fixture();
  const auto eps = heads::encode_episodes(f.model, f.data);
  heads::HeadsConfig c = tiny_config();
  EXPECT_TRUE(prepare_caption_texts(f.model, c.train).empty());  // share 0
  c.train.caption_text_share = 0.5;
  EXPECT_TRUE(prepare_caption_texts(f.model, c.train).empty());  // "train": the episodes' own
  c.train.caption_text_corpus = "grammar";
  c.train.caption_noise = 0.05;
  const Fixture g = make_grammar_fixture();
  const auto texts = prepare_caption_texts(g.model, c.train);
  EXPECT_EQ(texts.size(), grammar_sentences().size());
  ASSERT_FALSE(texts.empty());
  EXPECT_EQ(texts[0].z_l_mu.cols(), 8);
  EXPECT_EQ(g.model.tokenizer().decode(texts[0].caption), sim::normalise_text(grammar_sentences()[0]));
  for (const auto& x : texts) {
    ASSERT_TRUE(x.label.has_value());
    EXPECT_EQ(sim::parse_instruction(g.model.tokenizer().decode(x.caption)), x.label);
  }
  const auto geps = heads::encode_episodes(g.model, g.data);
  for (const bool grammar : {false, true}) {
    c.train.caption_text_corpus = grammar ? "grammar" : "train";
    heads::Heads h = heads::Heads::create(c, g.model.tokenizer().size(), 8);
    std::vector<std::vector<int>> corpus;
    for (const auto& e : geps) corpus.push_back(e.caption);
    pretrain_lm(h, corpus, nullptr, false);
    heads::TrainStats st;
    train_caption_head(h, true, geps, &st, false, grammar ? texts : std::vector<heads::EncodedEpisode>{});
    EXPECT_LT(st.caption_loss, st.caption_loss_first) << grammar;
  }
  // Text rows moved across the modality gap (caption_text_shift) train too, and differently.
  {
    c.train.caption_text_corpus = "grammar";
    heads::Heads plain = heads::Heads::create(c, g.model.tokenizer().size(), 8);
    c.train.caption_text_shift = true;
    heads::Heads shifted = heads::Heads::create(c, g.model.tokenizer().size(), 8);
    c.train.caption_text_shift = false;
    heads::TrainStats st;
    train_caption_head(plain, true, geps, nullptr, false, texts);
    train_caption_head(shifted, true, geps, &st, false, texts);
    EXPECT_LT(st.caption_loss, st.caption_loss_first);
    models::ParamList<float> lp, ls;
    plain.mapper.collect(lp);
    shifted.mapper.collect(ls);
    bool moved = false;
    for (size_t i = 0; i < lp.size(); ++i) moved = moved || lp[i]->value != ls[i]->value;
    EXPECT_TRUE(moved);
  }
  // Share 0: text pairs are ignored (the paper's batches, bit for bit).
  heads::HeadsConfig paper = tiny_config();
  heads::Heads a = heads::Heads::create(paper, g.model.tokenizer().size(), 8);
  heads::Heads b = heads::Heads::create(paper, g.model.tokenizer().size(), 8);
  train_caption_head(a, true, geps, nullptr, false);
  train_caption_head(b, true, geps, nullptr, false, texts);
  auto pa = a.mapper, pb = b.mapper;
  models::ParamList<float> la, lb;
  pa.collect(la);
  pb.collect(lb);
  for (size_t i = 0; i < la.size(); ++i) EXPECT_EQ(la[i]->value, lb[i]->value) << la[i]->name;
  // Text rows need text embeddings; the "grammar" corpus needs its sentences.
  std::vector<heads::EncodedEpisode> bad(1);
  bad[0].caption = {1};
  heads::Heads h = heads::Heads::create(c, g.model.tokenizer().size(), 8);
  EXPECT_THROW(train_caption_head(h, true, geps, nullptr, false, bad), Error);
  EXPECT_THROW(train_caption_head(h, true, geps, nullptr, false), Error);
}

// caption_target "canonical": every label has one canonical phrasing, a phrasing of that label
// with no held-out word; every phrasing of a command maps to it (and "instruction" maps nothing);
// a row without a label is refused; the grammar's text rows carry their labels. The mapper learning it reaches a lower caption loss
// than learning the episodes' own wordings (one sentence per command instead of many), and the
// key round-trips the config, written only when not the paper's.
TEST(CaptionTraining, CanonicalCaptionTargetSaysOnePhrasingPerCommand) {
  std::set<std::string> canonical;
  for (const auto& label : sim::all_labels()) {
    const std::string c = canonical_phrasing(label);
    EXPECT_FALSE(sim::phrasing_held_out(c)) << c;
    const auto back = sim::parse_instruction(c);
    ASSERT_TRUE(back.has_value()) << c;
    EXPECT_EQ(*back, label) << c;
    canonical.insert(c);
  }
  EXPECT_EQ(canonical.size(), sim::all_labels().size());

  const Fixture g = make_grammar_fixture();
  const auto& tok = g.model.tokenizer();
  heads::HeadsConfig c = tiny_config();
  EXPECT_FALSE(caption_target_fn(c.train, tok));
  c.train.caption_target = "canonical";
  const auto target = caption_target_fn(c.train, tok);
  ASSERT_TRUE(target);
  const auto label = sim::all_labels()[7];
  const auto want = tok.encode(canonical_phrasing(label), false, false);
  for (const auto& p : sim::all_phrasings(label))
    EXPECT_EQ(target(tok.encode(p, false, false), label), want) << p;
  EXPECT_THROW(target(want, std::nullopt), Error);

  // Each episode's caption is a random one of its phrasings, so wordings vary within a command.
  auto geps = heads::encode_episodes(g.model, g.data);
  Rng rng(4);
  for (size_t i = 0; i < geps.size(); ++i) {
    const auto& ph = g.data.episodes[i].phrasings;
    std::string p;
    do p = ph[rng.below(ph.size())]; while (sim::phrasing_held_out(p));
    geps[i].caption = tok.encode(p, false, false);
  }
  const auto corpus = lm_corpus("grammar", tok, g.data);
  double loss[2];
  for (const bool canon : {false, true}) {
    heads::HeadsConfig k = tiny_config();
    k.train.caption_steps = 200;
    heads::Heads h = heads::Heads::create(k, tok.size(), 8);
    pretrain_lm(h, corpus, nullptr, false);
    heads::TrainStats st;
    train_caption_head(h, true, geps, &st, false, {}, canon ? target : CaptionTargetFn{});
    loss[canon] = st.caption_loss;
  }
  EXPECT_LT(loss[1], loss[0]);

  EXPECT_FALSE(tiny_config().to_json()["train"].contains("caption_target"));
  EXPECT_EQ(heads::HeadsConfig::from_json(c.to_json()).train.caption_target, "canonical");
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"caption_target", "shortest"}}}}), Error);
}

// "train" holds the data's phrasings only; "grammar" every label's phrasings, held-out label
// combinations included, and never a held-out word.
TEST(CaptionTraining, LmCorpusGrammarAddsHeldOutLabelsNotHeldOutWords) {
  const Fixture f = make_fixture();
  std::vector<std::string> words;
  for (const auto& l : sim::all_labels())
    for (const auto& p : sim::all_phrasings(l)) words.push_back(p);
  const auto tok = models::Tokenizer::build(words);  // knows every word, held-out ones too
  const auto train = lm_corpus("train", tok, f.data);
  const auto grammar = lm_corpus("grammar", tok, f.data);
  size_t phrasings = 0;
  for (const auto& e : f.data.episodes) phrasings += e.phrasings.size();
  EXPECT_EQ(train.size(), phrasings);
  EXPECT_GT(grammar.size(), 10 * train.size());
  std::set<std::vector<int>> in_grammar(grammar.begin(), grammar.end());
  for (const auto& s : train) EXPECT_TRUE(in_grammar.count(s)) << tok.decode(s);
  int held_out_labels = 0;
  for (const auto& s : grammar) {
    const std::string text = tok.decode(s);
    ASSERT_FALSE(sim::phrasing_held_out(text)) << text;
    const auto label = sim::parse_instruction(text);
    ASSERT_TRUE(label.has_value()) << text;
    held_out_labels += sim::label_held_out(*label);
  }
  EXPECT_GT(held_out_labels, 0);
  EXPECT_THROW(lm_corpus("web", tok, f.data), Error);
}

// The policy alone on clean demonstrations, then with noise-injected ones. Held out: the same
// commands on states the clean demonstrations never visit (the demonstrator on a board perturbed
// with other noise; the tiny model's untrained text encoder gives unrelated commands unrelated z,
// so fresh commands could not be imitated by any policy). The imitation error there must fall
// well below the zero action's, and further with noise-injected training (DART's point).

}  // namespace
}  // namespace clasp::heads
