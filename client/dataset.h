// Turns simulator episodes (sim/episode_io.h) into wire requests: a behaviour is the episode's
// first T feature rows (the state before each of its T actions) and its T actions.
#pragma once

#include <string>
#include <vector>

#include "idl/api.h"
#include "sim/episode.h"

namespace clasp::client {

/// The episode as a trajectory of per-step features; frames when `use_frames` and it has them.
api::Trajectory to_trajectory(const sim::Episode& e, bool use_frames = false);
/// An ingest request for the episode (instruction and label key included).
api::IngestRequest to_ingest(const sim::Episode& e, uint32_t shard, bool use_frames = false);

}  // namespace clasp::client
