// Which tower loses what on held-out labels: a k-NN probe of the label fields (task family,
// pushed block, target) that each embedding carries. Every test episode's text embedding (its
// own instruction) and behaviour embedding is classified field by field by a vote of its k
// nearest reference embeddings (training episodes, cosine of the means), in four ways:
//   text -> text, behaviour -> behaviour       (what each tower's own geometry separates)
//   behaviour -> text, text -> behaviour       (the cross-modal neighbours retrieval uses)
// A held-out label never occurs among the references, but each of its fields does (other
// combinations), so a field read right here is a field the embedding composes.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "models/eval/retrieval.h"

namespace clasp::models {

struct FieldProbeRow {
  std::string probe;     // "text->text", "behaviour->behaviour", "behaviour->text", "text->behaviour"
  std::string subgroup;  // "held_out_label", "held_out_phrasing", "seen"
  int items = 0;
  double family = 0, block = 0, target = 0;  // percent of items whose vote is right
};

struct FieldProbe {
  int k = 0, references = 0;
  std::vector<FieldProbeRow> rows;  // probe-major, non-empty subgroups only
  nlohmann::json to_json() const;
};

/// k in [1, reference items]; both splits need consistent embeddings (clasp::Error otherwise).
FieldProbe probe_fields(const SplitEmbeddings& reference, const SplitEmbeddings& test, int k);

}  // namespace clasp::models
