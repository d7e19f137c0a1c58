#include "models/core/checkpoint.h"

#include <unordered_set>

#include "common/binary_io.h"

namespace clasp::models {

namespace {
constexpr int kMaxDim = 1 << 24;
constexpr uint64_t kMaxTensors = 1 << 20;
}  // namespace

void Checkpoint::save(const std::string& path) const {
  BinaryWriter w;
  w.put_string(meta_json);
  w.put<uint64_t>(tensors.size());
  for (const auto& t : tensors) {
    CLASP_ASSERT(t.data.size() == static_cast<size_t>(t.rows) * t.cols, "tensor ", t.name);
    w.put_string(t.name);
    w.put<int32_t>(t.rows);
    w.put<int32_t>(t.cols);
    w.put_vector(t.data);
  }
  w.commit(path, kCheckpointMagic, kCheckpointVersion);
}

Checkpoint Checkpoint::load(const std::string& path) {
  BinaryReader r = BinaryReader::open(path, kCheckpointMagic, 1, kCheckpointVersion);
  Checkpoint c;
  c.meta_json = r.get_string("meta", 64u << 20);
  const uint64_t n = r.get<uint64_t>("tensor count");
  CLASP_CHECK_CODE(n <= kMaxTensors, ErrorCode::kCorrupt, path, ": implausible tensor count ", n);
  std::unordered_set<std::string> seen;
  c.tensors.reserve(n);
  for (uint64_t i = 0; i < n; ++i) {
    NamedTensor t;
    t.name = r.get_string("tensor name", 4096);
    t.rows = r.get<int32_t>("tensor rows");
    t.cols = r.get<int32_t>("tensor cols");
    CLASP_CHECK_CODE(t.rows >= 0 && t.cols >= 0 && t.rows <= kMaxDim && t.cols <= kMaxDim,
                     ErrorCode::kCorrupt, path, ": tensor '", t.name, "' has shape ", t.rows,
                     "x", t.cols);
    t.data = r.get_vector<float>("tensor data", static_cast<uint64_t>(t.rows) * t.cols);
    CLASP_CHECK_CODE(t.data.size() == static_cast<size_t>(t.rows) * t.cols, ErrorCode::kCorrupt,
                     path, ": tensor '", t.name, "' holds ", t.data.size(), " values for shape ",
                     t.rows, "x", t.cols);
    CLASP_CHECK_CODE(seen.insert(t.name).second, ErrorCode::kCorrupt, path,
                     ": duplicate tensor '", t.name, "'");
    c.tensors.push_back(std::move(t));
  }
  r.expect_end();
  return c;
}

void Checkpoint::add(const std::string& name, const MatF& value) {
  NamedTensor t;
  t.name = name;
  t.rows = static_cast<int>(value.rows());
  t.cols = static_cast<int>(value.cols());
  t.data.assign(value.data(), value.data() + value.size());
  tensors.push_back(std::move(t));
}

bool Checkpoint::has(const std::string& name) const {
  for (const auto& t : tensors)
    if (t.name == name) return true;
  return false;
}

const NamedTensor& Checkpoint::get(const std::string& name) const {
  for (const auto& t : tensors)
    if (t.name == name) return t;
  CLASP_CHECK_CODE(false, ErrorCode::kCorrupt, "checkpoint has no tensor '", name, "'");
  return tensors.front();  // unreachable
}

void Checkpoint::add_params(const ParamList<float>& params, bool moments) {
  for (const auto* p : params) {
    add(p->name, p->value);
    if (moments && p->m.size() == p->value.size()) {
      add(p->name + "@m", p->m);
      add(p->name + "@v", p->v);
    }
  }
}

namespace {
void copy_into(const NamedTensor& t, MatF& dst) {
  CLASP_CHECK_CODE(t.rows == dst.rows() && t.cols == dst.cols(), ErrorCode::kCorrupt,
                   "checkpoint tensor '", t.name, "' is ", t.rows, "x", t.cols,
                   " but the model expects ", dst.rows(), "x", dst.cols());
  dst = Eigen::Map<const MatF>(t.data.data(), t.rows, t.cols);
}
}  // namespace

void Checkpoint::load_params(const ParamList<float>& params, bool moments) const {
  for (auto* p : params) {
    copy_into(get(p->name), p->value);
    if (moments && has(p->name + "@m")) {
      p->m.resize(p->value.rows(), p->value.cols());
      p->v.resize(p->value.rows(), p->value.cols());
      copy_into(get(p->name + "@m"), p->m);
      copy_into(get(p->name + "@v"), p->v);
    }
  }
}

}  // namespace clasp::models
