// Zero-shot retrieval between texts and behaviours, both directions, R@1/5/10.
// Item i of a split is an episode: its behaviour embedding b_i, its own instruction's embedding
// t_i and its semantic label. Text -> behaviour: query t_i, rank the gallery's b_j. Behaviour ->
// text: query b_i, rank the gallery's t_j. A hit at k is
//   strict:   the query's own partner is in the top k
//   semantic: some top-k item carries the query's semantic label (any phrasing of the same task)
// Galleries: `gallery` random episodes (every member queried, averaged over `galleries` draws,
// the paper's setting at 15) or the whole split (gallery <= 0).
// Breakdowns of R@1 by unseen subgroup (the query's episode: held-out label, or a seen label
// worded with held-out phrasing; sim/split.h) and by task family show where the errors live.
// Scores (higher = better):
//   ip:     mu . mu'                                    (means only)
//   csd:    -(||mu - mu'||^2 + sum sigma^2 + sum sigma'^2)  (expected squared distance, PCME++)
//   sample: z . z' with one reparameterised sample per item (what training sees; noisy)
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "models/clasp_model.h"
#include "sim/episode_io.h"

namespace clasp::models {

enum class RetrievalScore { kInnerProduct, kCsd, kSample };
RetrievalScore parse_score(std::string_view name);  // "ip" | "csd" | "sample"
const char* score_name(RetrievalScore s);

struct RecallAtK {
  double r1 = 0, r5 = 0, r10 = 0;  // percent
};

/// How often the top-1 item's label agrees with the query's, field by field (percent): which part
/// of a task (family, pushed block, target block/location) the model gets wrong.
struct FieldAgreement {
  double family = 0, block = 0, target = 0;
};

/// R@1 of the queries in one subgroup (percent), both directions.
struct GroupRecall {
  std::string name;
  int items = 0;  // episodes of the split in the group
  double text_to_behaviour_strict = 0, text_to_behaviour_semantic = 0;
  double behaviour_to_text_strict = 0, behaviour_to_text_semantic = 0;
};

struct RetrievalReport {
  int gallery = 0;    // items per gallery (the split size when whole)
  int galleries = 0;  // random galleries averaged (1 for the whole split)
  int items = 0;      // episodes in the split
  std::string score;
  RecallAtK text_to_behaviour_strict, text_to_behaviour_semantic;
  RecallAtK behaviour_to_text_strict, behaviour_to_text_semantic;
  FieldAgreement text_to_behaviour_fields, behaviour_to_text_fields;
  // "held_out_label", "held_out_phrasing" (seen label, held-out words), "seen"; only non-empty
  // groups are listed.
  std::vector<GroupRecall> by_subgroup;
  std::vector<GroupRecall> by_family;  // sim::family_name order, non-empty families only
  // Strict misses at R@5 by the query's semantic label (key, queries missed over all galleries),
  // most first: an R@5 below 100 names the tasks it fails on.
  std::vector<std::pair<std::string, int>> text_to_behaviour_r5_misses, behaviour_to_text_r5_misses;

  nlohmann::json to_json() const;
};

struct RetrievalOptions {
  int gallery = 15;     // <= 0 or >= split size: the whole split
  int galleries = 200;  // random galleries to average
  RetrievalScore score = RetrievalScore::kInnerProduct;
  uint64_t seed = 1;    // gallery draws and sample noise
};

/// Embeddings of a split's episodes (behaviours and their own instructions), each episode's
/// semantic label and the instruction its text embedding encodes.
struct SplitEmbeddings {
  std::vector<GaussianEmbedding> text, behaviour;
  std::vector<sim::SemanticLabel> labels;
  std::vector<std::string> instructions;
};
SplitEmbeddings embed_split(const ClaspModel& model, const sim::Dataset& data);

RetrievalReport evaluate_retrieval(const SplitEmbeddings& e, const RetrievalOptions& options);

}  // namespace clasp::models
