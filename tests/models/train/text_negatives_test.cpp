// Near-miss text negatives: each is a command about the episode's pushed block that its behaviour
// did not achieve (the oracle's verdict), never its own label, another true description of it, a
// held-out label combination or a held-out word; every such train label is listed.
#include "models/train/text_negatives.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "models/train/episode_data.h"
#include "sim/board.h"
#include "sim/describes.h"
#include "sim/generate.h"
#include "sim/instructions.h"
#include "sim/split.h"

namespace clasp::models {
namespace {

const sim::Dataset& episodes() {
  static const sim::Dataset d = [] {
    sim::GenerateConfig g;
    g.split = sim::Split::kTrain;
    g.episodes = 20;  // 4 per family
    g.seed = 919;
    return sim::generate_dataset(g, [] { return sim::make_true_state_features(); });
  }();
  return d;
}

ClaspModel tiny_model(int text_negatives) {
  ClaspConfig c;
  c.embed_dim = 8;
  c.text = {8, 1, 2, 16, 0.0};
  c.behaviour = {8, 1, 2, 16, 0.0};
  c.head_hidden = 16;
  c.train.text_negatives = text_negatives;
  std::vector<std::string> corpus;
  for (const auto& l : sim::all_labels())  // every train word, so no phrasing meets <unk>
    for (const auto& p : sim::all_phrasings(l))
      if (!sim::phrasing_held_out(p)) corpus.push_back(p);
  return ClaspModel::create(c, Tokenizer::build(corpus), episodes().episodes[0].feature_dim, 1);
}

TEST(TextNegatives, NearMissesAreExactlyTheUnachievedTrainCommandsAboutThePushedBlock) {
  const ClaspModel model = tiny_model(1);
  const TextNegatives negatives(model);
  const auto& labels = sim::all_labels();
  for (const auto& e : episodes().episodes) {
    const auto near = negatives.near_misses(e);
    const std::set<uint16_t> listed(near.begin(), near.end());
    EXPECT_EQ(listed.size(), near.size()) << "no label twice";
    for (size_t i = 0; i < labels.size(); ++i) {
      const auto& l = labels[i];
      const bool expected = l.block == e.label.block && !sim::label_held_out(l) &&
                            !(l == e.label) && !sim::label_describes(l, e);
      EXPECT_EQ(listed.count(static_cast<uint16_t>(i)) == 1, expected) << l.key() << " for " << e.label.key();
    }
    EXPECT_GT(near.size(), 50u) << e.label.key();  // ~150 labels name each block
    EXPECT_FALSE(listed.count(static_cast<uint16_t>(
        std::find(labels.begin(), labels.end(), e.label) - labels.begin())));
  }
  sim::Episode one_state;
  one_state.states = {episodes().episodes[0].states.front()};
  EXPECT_TRUE(negatives.near_misses(one_state).empty());
}

TEST(TextNegatives, DrawsTrainPhrasingsOfNearMissesOnly) {
  const ClaspModel model = tiny_model(1);
  const TextNegatives negatives(model);
  const auto& e = episodes().episodes[3];
  const auto near = negatives.near_misses(e);
  ASSERT_FALSE(near.empty());
  std::set<std::vector<int>> allowed;
  for (uint16_t i : near)
    for (const auto& p : sim::all_phrasings(sim::all_labels()[i]))
      if (!sim::phrasing_held_out(p)) allowed.insert(model.tokens(p));
  Rng a(5), b(5);
  std::vector<std::vector<int>> out, again;
  negatives.draw(near, 40, a, out);
  negatives.draw(near, 40, b, again);
  ASSERT_EQ(out.size(), 40u);
  EXPECT_EQ(out, again);  // the same stream draws the same texts
  for (const auto& t : out) EXPECT_TRUE(allowed.count(t));
  EXPECT_GT(std::set<std::vector<int>>(out.begin(), out.end()).size(), 20u);
  negatives.draw({}, 5, a, out);  // an episode without near misses adds nothing
  EXPECT_EQ(out.size(), 40u);
}

TEST(TextNegatives, PreparedEpisodesListThemOnlyWhenTheConfigAsks) {
  const auto with = prepare_episodes(tiny_model(2), episodes(), true);
  const auto without = prepare_episodes(tiny_model(0), episodes(), true);
  ASSERT_EQ(with.size(), without.size());
  const TextNegatives negatives(tiny_model(2));
  size_t k = 0;
  for (const auto& e : episodes().episodes) {
    if (!e.success) continue;
    EXPECT_EQ(with[k].near_misses, negatives.near_misses(e));
    EXPECT_TRUE(without[k].near_misses.empty());
    ++k;
  }
}

}  // namespace
}  // namespace clasp::models
