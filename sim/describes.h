// Whether a semantic label describes what an episode did, judged by Language-Table's own success
// oracle instead of by equality with the episode's label. A behaviour has many true descriptions
// (pushing the red moon next to the blue cube may also put it "to the left of the blue cube" or
// "in the top left corner"); the paper judged captions by watching the behaviour, and this is the
// automatic stand-in for that: the caption's command, posed at the episode's first state, is not
// yet achieved there and is achieved at its last.
#pragma once

#include <vector>

#include "sim/episode.h"

namespace clasp::sim {

/// True when `label`'s task, built on the episode's first state (Task::from_label), does not hold
/// at that state and holds at the last. False for labels that cannot be posed there (the anchor
/// is the pushed block; separate_blocks for a block with no joined neighbours, or naming another
/// avoid set than the one the first state has). Throws on an episode with fewer than 2 states.
bool label_describes(const SemanticLabel& label, const Episode& episode);

/// Every grammar label (all_labels()) that describes the episode, in all_labels() order. A
/// successful demonstration is described by its own label and, often, by several others.
std::vector<SemanticLabel> describing_labels(const Episode& episode);

/// The share of the grammar's labels (all_labels()) that describe the episode: what a captioner
/// naming a uniformly random label scores on it, the chance level of label_describes.
double describing_label_share(const Episode& episode);

}  // namespace clasp::sim
