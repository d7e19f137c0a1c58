#include "index/index_io.h"

#include <filesystem>

#include "common/binary_io.h"
#include "common/error.h"
#include "index/flat_index.h"
#include "index/hnsw_index.h"

namespace clasp::index {

namespace {
constexpr char kMagic[] = "CLASPIDX";
// v1: fp32 rows only. v2: the row storage (fp32 / fp16 / int8 + scales) is recorded per store.
constexpr uint32_t kVersion = 2, kMinVersion = 1;
}  // namespace

void save_index(const Index& index, const std::string& path, uint64_t generation) {
  BinaryWriter w;
  w.put_string(index.description());
  w.put<uint64_t>(generation);
  if (const auto* flat = dynamic_cast<const FlatIndex*>(&index)) {
    auto lock = flat->read_lock();
    flat->store().save(w);
  } else if (const auto* hnsw = dynamic_cast<const HnswIndex*>(&index)) {
    hnsw->save(w);
  } else {
    CLASP_CHECK_CODE(false, ErrorCode::kUnsupported, index.description(), ": no snapshot format for this index");
  }
  w.commit(path, std::string_view(kMagic, 8), kVersion);
}

std::unique_ptr<Index> load_index(const std::string& path, const LoadOptions& options, uint64_t* generation) {
  BinaryReader r = BinaryReader::open(path, std::string_view(kMagic, 8), kMinVersion, kVersion);
  const std::string desc = r.get_string("description", 256);
  const uint64_t gen = r.get<uint64_t>("generation");
  std::unique_ptr<Index> out;
  if (desc == "Flat" || desc.rfind("Flat,", 0) == 0) {
    out = std::make_unique<FlatIndex>(VectorStore::load(r, options.map));
    CLASP_CHECK_CODE(out->description() == desc, ErrorCode::kCorrupt, path, ": snapshot of '", desc,
                     "' holds rows stored as '", out->description(), "'");
  } else if (desc.rfind("HNSW", 0) == 0) {
    out = HnswIndex::load(r, desc, options.map);
  } else {
    CLASP_CHECK_CODE(false, ErrorCode::kUnsupported, path, ": unknown index type '", desc, "'");
  }
  r.expect_end();
  if (generation) *generation = gen;
  return out;
}

SnapshotInfo inspect_index(const std::string& path) {
  BinaryReader r = BinaryReader::open(path, std::string_view(kMagic, 8), kMinVersion, kVersion);
  SnapshotInfo info;
  info.description = r.get_string("description", 256);
  info.generation = r.get<uint64_t>("generation");
  info.dim = r.get<uint64_t>("dim");
  if (r.version() >= 2) r.get<uint32_t>("storage");  // spelled out in the description
  info.items = r.get<uint64_t>("item count");
  info.file_bytes = std::filesystem::file_size(path);
  return info;
}

}  // namespace clasp::index
