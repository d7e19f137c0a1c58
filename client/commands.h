// The `clasp` CLI's subcommands as library functions (client/main.cpp only parses flags). Each
// prints a human-readable answer, or JSON with `json`, to stdout and returns the exit code
// (0 ok, 1 service error reply, 2 bad usage or transport failure).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "client/client.h"

namespace clasp::client {

int cmd_query(Client& c, const std::string& text, uint32_t k, const std::string& score, bool json);
/// EPISODE is a behaviour id (digits) or DATASET_DIR[:INDEX] (episode INDEX, default 0). Without
/// `n_best`, the API's default n-best, at most `beam` (caption_n_best).
int cmd_caption(Client& c, const std::string& episode, uint32_t beam, std::optional<uint32_t> n_best, bool json);
/// The n-best a caption request carries: `n_best` as given (the daemon validates it), else the
/// API's default capped at the beam, so that `--beam 1` alone asks for one caption.
uint32_t caption_n_best(uint32_t beam, std::optional<uint32_t> n_best);
/// Ingests every episode of DATASET_DIR, spread over the deployment's shards round-robin.
int cmd_ingest(Client& c, const std::string& dataset_dir, bool frames, bool json);
int cmd_status(Client& c, bool json);
/// R@k over the episodes of DATASET_DIR (query = instruction, wanted = label key).
int cmd_eval(Client& c, const std::string& dataset_dir, const std::vector<uint32_t>& ks, const std::string& score,
             size_t limit, bool json);

}  // namespace clasp::client
