#include "sim/describes.h"

#include <optional>

#include "common/error.h"
#include "sim/instructions.h"
#include "sim/tasks.h"

namespace clasp::sim {

bool label_describes(const SemanticLabel& label, const Episode& episode) {
  CLASP_CHECK(episode.states.size() >= 2, "label_describes: episode ", episode.id, " has ",
              episode.states.size(), " states, at least 2 needed");
  const BoardState& first = episode.states.front();
  std::optional<Task> task;
  try {
    task = Task::from_label(label, first);
  } catch (const Error&) {
    return false;  // a command that cannot be posed on this layout describes nothing on it
  }
  // separate_blocks: from_label names the first state's own avoid set; other words do not fit.
  if (!(task->label() == label)) return false;
  return !task->succeeded(first) && task->succeeded(episode.states.back());
}

std::vector<SemanticLabel> describing_labels(const Episode& episode) {
  std::vector<SemanticLabel> out;
  for (const auto& l : all_labels())
    if (label_describes(l, episode)) out.push_back(l);
  return out;
}

double describing_label_share(const Episode& episode) {
  const auto& labels = all_labels();
  return labels.empty() ? 0.0
                        : static_cast<double>(describing_labels(episode).size()) /
                              static_cast<double>(labels.size());
}

}  // namespace clasp::sim
