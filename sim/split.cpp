#include "sim/split.h"

#include <array>

#include "common/error.h"
#include "sim/instructions.h"

namespace clasp::sim {
namespace {

// Held-out pushed block per family, indexed by TaskFamily (kBlocks indices).
constexpr std::array<int, kNumTaskFamilies> kHeldOutBlock{1, 3, 5, 7, 2};
constexpr std::array<std::string_view, 5> kHeldOutWords{"slide the ", "close to the ", "a little bit",
                                                        "separate the ", "diagonally"};

}  // namespace

std::string_view split_name(Split s) { return s == Split::kTrain ? "train" : "unseen"; }

Split parse_split(std::string_view name) {
  if (name == "train") return Split::kTrain;
  if (name == "unseen") return Split::kUnseen;
  CLASP_CHECK(false, "unknown split '", name, "' (expected train or unseen)");
  return Split::kTrain;
}

bool label_held_out(const SemanticLabel& l) {
  if (l.block == kHeldOutBlock[static_cast<int>(l.family)]) return true;
  const bool anchored = l.family == TaskFamily::kBlockToBlock ||
                        l.family == TaskFamily::kBlockToBlockRelativeLocation;
  return anchored && l.target_block >= 0 && l.target_block == (l.block + 3) % kNumBlocks;
}

bool phrasing_held_out(std::string_view p) {
  const std::string n = normalise_text(p) + " ";
  for (auto w : kHeldOutWords)
    if (n.find(w) != std::string::npos) return true;
  return false;
}

Split split_of(const SemanticLabel& label, std::string_view phrasing) {
  return (label_held_out(label) || phrasing_held_out(phrasing)) ? Split::kUnseen : Split::kTrain;
}

std::vector<std::string> split_phrasings(const SemanticLabel& label, Split split) {
  std::vector<std::string> out;
  for (auto& p : all_phrasings(label))
    if (split_of(label, p) == split) out.push_back(std::move(p));
  return out;
}

}  // namespace clasp::sim
