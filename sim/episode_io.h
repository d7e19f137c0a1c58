// Datasets on disk. A dataset is a directory: DIR/episodes.bin (every Episode, through
// common/binary_io: magic "CLASPEPS", version 1, CRC-32C, atomic write) and DIR/manifest.json
// (split, count, seed, feature source, success per family) for people and tools.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/episode.h"

namespace clasp::sim {

inline constexpr char kEpisodesMagic[] = "CLASPEPS";
inline constexpr uint32_t kEpisodesVersion = 1;

struct Dataset {
  std::string split;
  std::vector<Episode> episodes;
};

/// Generation facts recorded in the manifest (not needed to read the episodes back).
struct DatasetInfo {
  uint64_t seed = 0;
  std::string feature_source = "true_state";  // or "frame_encoder"
  bool frames = false;
};

/// Writes DIR/episodes.bin and DIR/manifest.json (creates DIR). Throws clasp::Error on I/O faults.
void save_dataset(const std::string& dir, const Dataset& dataset);
void save_dataset(const std::string& dir, const Dataset& dataset, const DatasetInfo& info);
/// Reads DIR/episodes.bin; truncated or corrupt input -> clasp::Error naming the file and fault.
Dataset load_dataset(const std::string& dir);

/// Reads one episodes.bin file (load_dataset without the directory convention).
Dataset decode_episodes(const std::string& path);

}  // namespace clasp::sim
