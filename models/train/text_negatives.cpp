#include "models/train/text_negatives.h"

#include "sim/describes.h"
#include "sim/instructions.h"
#include "sim/split.h"

namespace clasp::models {

TextNegatives::TextNegatives(const ClaspModel& model) {
  const auto& labels = sim::all_labels();
  CLASP_CHECK(labels.size() <= UINT16_MAX, "text negatives: too many labels to index");
  phrasings_.resize(labels.size());
  for (size_t i = 0; i < labels.size(); ++i) {
    if (sim::label_held_out(labels[i])) continue;
    for (const auto& p : sim::all_phrasings(labels[i]))
      if (!sim::phrasing_held_out(p)) phrasings_[i].push_back(model.tokens(p));
  }
}

std::vector<uint16_t> TextNegatives::near_misses(const sim::Episode& episode) const {
  std::vector<uint16_t> out;
  if (episode.states.size() < 2) return out;
  const auto& labels = sim::all_labels();
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i].block == episode.label.block && !phrasings_[i].empty() &&
        !(labels[i] == episode.label) && !sim::label_describes(labels[i], episode))
      out.push_back(static_cast<uint16_t>(i));
  return out;
}

void TextNegatives::draw(const std::vector<uint16_t>& near, int k, Rng& rng,
                         std::vector<std::vector<int>>& out) const {
  if (near.empty()) return;
  for (int j = 0; j < k; ++j) {
    const auto& ph = phrasings_.at(near[rng.below(static_cast<uint32_t>(near.size()))]);
    out.push_back(ph[rng.below(static_cast<uint32_t>(ph.size()))]);
  }
}

}  // namespace clasp::models
