// Index construction from a description string (faiss-style), used by tests, benchmarks, the
// tool and the daemon config:
//   "Flat"                           exact scan (FlatIndex), fp32 rows
//   "Flat,fp16" / "Flat,int8"        exact scan over fp16 / per-row-scaled int8 rows (row_codec.h)
//   "HNSW<M>[,ef=<n>][,efC=<n>]"     graph index, e.g. "HNSW32", "HNSW16,ef=128,efC=200"
// Whitespace around commas is ignored; anything else throws kInvalidArgument naming the part.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "index/hnsw_index.h"
#include "index/index.h"

namespace clasp::index {

/// A new, empty index of dimension dim described by `description`.
std::unique_ptr<Index> make_index(std::string_view description, size_t dim);

/// Row storage of a "Flat[,fp32|,fp16|,int8]" description (throws on anything malformed).
Storage parse_flat_storage(std::string_view description);

/// Parses an "HNSW..." description into its parameters (throws on anything malformed).
HnswParams parse_hnsw_description(std::string_view description);

}  // namespace clasp::index
