#include "sim/instructions.h"

#include <algorithm>
#include <unordered_map>
#include <unordered_set>

#include "common/error.h"
#include "sim/tasks.h"

namespace clasp::sim {
namespace {

using Strings = std::vector<std::string>;

const Strings kPushVerbs{"push the", "move the", "slide the", "put the"};
const Strings kBlockPreps{"to the", "towards the", "close to the", "next to the"};
const Strings kRelativeVerbs{"move the", "push the", "slide the"};
const Strings kBlockRelativeVerbs{"push the", "move the", "slide the", "put the", "bring the"};
const Strings kSlightly{"slightly", "a bit", "a little", "a little bit", "somewhat"};
const Strings kSeparateGroup{"group", "clump", "group of blocks"};

// block2absolutelocation synonyms (31 in all).
Strings absolute_synonyms(std::string_view loc) {
  if (loc == "top") return {"top side", "top", "towards your base"};
  if (loc == "bottom") return {"bottom side", "bottom"};
  if (loc == "center") return {"middle of the board", "center of the board", "center", "middle"};
  if (loc == "center_left") return {"left side of the board", "center left", "left side"};
  if (loc == "center_right") return {"right side of the board", "center right", "right side"};
  const bool top = loc.starts_with("top");
  const std::string side = loc.ends_with("left") ? "left" : "right";
  const std::string c = std::string(top ? "top " : "bottom ") + side;
  return {c + " of the board", c, std::string(top ? "upper " : "lower ") + side + " corner",
          c + " corner"};
}

// block2relativelocation direction words.
Strings cardinal_words(std::string_view d) {
  if (d == "up") return {"up", "upwards"};
  if (d == "down") return {"down", "downwards"};
  if (d == "left") return {"to the left", "left"};
  return {"to the right", "right"};
}

Strings relative_direction_phrases(std::string_view dir) {
  const auto us = dir.find('_');
  if (us == std::string_view::npos) return cardinal_words(dir);
  Strings out;
  for (const auto& a : cardinal_words(dir.substr(0, us)))
    for (const auto& b : cardinal_words(dir.substr(us + 1))) {
      out.push_back(a + " and " + b);
      out.push_back(a + " and then " + b);
      out.push_back("diagonally " + a + " and " + b);
      out.push_back(a + " and " + b + " diagonally");
    }
  return out;
}

// block2block_relative_location phrases (26 in all).
Strings block_relative_phrases(std::string_view dir) {
  if (dir == "up") return {"above the", "to the top side of the", "to the top of the"};
  if (dir == "down") return {"below the", "to the bottom side of the", "to the bottom of the"};
  if (dir == "left" || dir == "right") {
    const std::string s(dir);
    return {"just " + s + " of the", "to the " + s + " of the", s + " of the", "to the " + s + " side of the"};
  }
  const auto us = dir.find('_');
  const std::string v(dir.substr(0, us)), h(dir.substr(us + 1));
  const std::string vw = v == "up" ? "top" : "bottom";
  return {"to the " + vw + " " + h + " side of the", "to the " + vw + " " + h + " of the",
          "diagonally " + v + " and to the " + h + " of the"};
}

Strings separate_objects(const SemanticLabel& l) {
  if (l.location == "group") return kSeparateGroup;
  if (l.location == "rest") return {"rest of the blocks"};
  std::vector<int> a(l.avoid_blocks.begin(), l.avoid_blocks.end());
  std::sort(a.begin(), a.end());
  if (a.size() == 1) return {block_words(a[0])};
  if (a.size() == 2)
    return {block_words(a[0]) + " and " + block_words(a[1]), block_words(a[1]) + " and " + block_words(a[0])};
  if (a.size() == 3)
    return {block_words(a[0]) + ", " + block_words(a[1]) + ", and " + block_words(a[2])};
  CLASP_CHECK(false, "separate_blocks label needs 1-3 avoid blocks or location group/rest: ", l.key());
  return {};
}

struct ParseTable {
  std::unordered_map<std::string, size_t> by_text;  // normalised phrasing -> index in all_labels()
};

const ParseTable& parse_table() {
  static const ParseTable table = [] {
    ParseTable t;
    const auto& labels = all_labels();
    for (size_t i = 0; i < labels.size(); ++i)
      for (const auto& p : all_phrasings(labels[i])) {
        const auto [it, inserted] = t.by_text.emplace(normalise_text(p), i);
        CLASP_ASSERT(inserted || it->second == i, "phrasing '", p, "' is ambiguous");
      }
    return t;
  }();
  return table;
}

}  // namespace

std::string block_words(int block) {
  CLASP_CHECK(block >= 0 && block < kNumBlocks, "block index ", block, " out of range");
  return std::string(kBlocks[block].name);
}

std::vector<std::string> all_phrasings(const SemanticLabel& l) {
  const std::string a = block_words(l.block);
  Strings out;
  switch (l.family) {
    case TaskFamily::kBlockToBlock: {
      const std::string b = block_words(l.target_block);
      for (const auto& v : kPushVerbs)
        for (const auto& p : kBlockPreps) out.push_back(v + " " + a + " " + p + " " + b);
      break;
    }
    case TaskFamily::kBlockToAbsoluteLocation: {
      bool known = false;
      for (const auto& loc : absolute_locations()) known |= loc.name == l.location;
      CLASP_CHECK(known, "unknown absolute location '", l.location, "'");
      for (const auto& v : kPushVerbs)
        for (const auto& s : absolute_synonyms(l.location))
          out.push_back(s.starts_with("towards") ? v + " " + a + " " + s : v + " " + a + " to the " + s);
      break;
    }
    case TaskFamily::kBlockToRelativeLocation: {
      const auto slash = l.location.find('/');
      CLASP_CHECK(slash != std::string::npos, "relative location '", l.location, "' needs /near or /far");
      const std::string dir = l.location.substr(0, slash), mag = l.location.substr(slash + 1);
      (void)direction_vector(dir);
      CLASP_CHECK(mag == "near" || mag == "far", "relative magnitude '", mag, "'");
      const Strings phrases = relative_direction_phrases(dir);
      for (const auto& v : kRelativeVerbs)
        for (const auto& d : phrases) {
          if (mag == "far") {
            out.push_back(v + " " + a + " " + d);
            continue;
          }
          out.push_back("slightly " + v + " " + a + " " + d);
          for (const auto& s : kSlightly) out.push_back(v + " " + a + " " + s + " " + d);
          for (const auto& s : kSlightly) out.push_back(v + " " + a + " " + d + " " + s);
        }
      break;
    }
    case TaskFamily::kBlockToBlockRelativeLocation: {
      (void)direction_vector(l.location);
      const std::string b = block_words(l.target_block);
      for (const auto& v : kBlockRelativeVerbs)
        for (const auto& p : block_relative_phrases(l.location)) out.push_back(v + " " + a + " " + p + " " + b);
      break;
    }
    case TaskFamily::kSeparateBlocks:
      for (const auto& y : separate_objects(l)) {
        out.push_back("pull the " + a + " apart from the " + y);
        out.push_back("move the " + a + " away from the " + y);
        out.push_back("separate the " + a + " from the " + y);
      }
      break;
  }
  // Remove duplicates, keeping the first occurrence's order.
  Strings unique;
  std::unordered_set<std::string> seen;
  for (auto& s : out)
    if (seen.insert(s).second) unique.push_back(std::move(s));
  return unique;
}

std::string sample_instruction(const SemanticLabel& label, Rng& rng) {
  const auto all = all_phrasings(label);
  CLASP_ASSERT(!all.empty());
  return all[rng.below(all.size())];
}

const std::vector<SemanticLabel>& all_labels() {
  static const std::vector<SemanticLabel> labels = [] {
    std::vector<SemanticLabel> out;
    for (int a = 0; a < kNumBlocks; ++a) {
      for (int b = 0; b < kNumBlocks; ++b)
        if (a != b) out.push_back(SemanticLabel::make(TaskFamily::kBlockToBlock, a, b, ""));
      for (const auto& loc : absolute_locations())
        out.push_back(SemanticLabel::make(TaskFamily::kBlockToAbsoluteLocation, a, -1, std::string(loc.name)));
      for (auto dir : direction_names())
        for (const char* mag : {"near", "far"})
          out.push_back(SemanticLabel::make(TaskFamily::kBlockToRelativeLocation, a, -1, std::string(dir) + "/" + mag));
      for (int b = 0; b < kNumBlocks; ++b)
        if (a != b)
          for (auto dir : direction_names())
            out.push_back(SemanticLabel::make(TaskFamily::kBlockToBlockRelativeLocation, a, b, std::string(dir)));
      // separate_blocks: every avoid set of 1-3 other blocks, then the group / rest forms.
      for (int mask = 1; mask < (1 << kNumBlocks); ++mask) {
        if (mask & (1 << a)) continue;
        const int n = __builtin_popcount(static_cast<unsigned>(mask));
        if (n > 3) continue;
        SemanticLabel l = SemanticLabel::make(TaskFamily::kSeparateBlocks, a, -1, "");
        for (int b = 0; b < kNumBlocks; ++b)
          if (mask & (1 << b)) l.avoid_blocks.push_back(static_cast<int8_t>(b));
        out.push_back(l);
      }
      out.push_back(SemanticLabel::make(TaskFamily::kSeparateBlocks, a, -1, "group"));
      out.push_back(SemanticLabel::make(TaskFamily::kSeparateBlocks, a, -1, "rest"));
    }
    return out;
  }();
  return labels;
}

std::optional<SemanticLabel> parse_instruction(std::string_view text) {
  const auto& t = parse_table();
  const auto it = t.by_text.find(normalise_text(text));
  if (it == t.by_text.end()) return std::nullopt;
  return all_labels()[it->second];
}

}  // namespace clasp::sim
