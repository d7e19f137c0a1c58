#include "client/dataset.h"

#include "common/error.h"

namespace clasp::client {

api::Trajectory to_trajectory(const sim::Episode& e, bool use_frames) {
  api::Trajectory t;
  const int steps = e.num_steps();
  CLASP_CHECK(steps > 0, "episode ", e.id, " has no actions");
  t.steps = static_cast<uint32_t>(steps);
  t.actions.reserve(2 * static_cast<size_t>(steps));
  for (const auto& a : e.actions) {
    t.actions.push_back(static_cast<float>(a.x));
    t.actions.push_back(static_cast<float>(a.y));
  }
  if (use_frames && !e.frames.empty()) {
    CLASP_CHECK(e.frames.size() >= static_cast<size_t>(steps), "episode ", e.id, " has ", e.frames.size(),
                " frames for ", steps, " steps");
    t.frames.assign(e.frames.begin(), e.frames.begin() + steps);
    return t;
  }
  CLASP_CHECK(e.feature_dim > 0, "episode ", e.id, " has no features");
  const size_t f = static_cast<size_t>(e.feature_dim);
  CLASP_CHECK(e.features.size() >= f * static_cast<size_t>(steps), "episode ", e.id, " has ", e.features.size(),
              " feature values for ", steps, " steps of width ", f);
  t.feature_dim = static_cast<uint32_t>(f);
  t.features.assign(e.features.begin(), e.features.begin() + static_cast<long>(f * static_cast<size_t>(steps)));
  return t;
}

api::IngestRequest to_ingest(const sim::Episode& e, uint32_t shard, bool use_frames) {
  api::IngestRequest r;
  r.shard = shard;
  r.behaviour = to_trajectory(e, use_frames);
  r.instruction = e.instruction;
  r.label = e.label.key();
  return r;
}

}  // namespace clasp::client
