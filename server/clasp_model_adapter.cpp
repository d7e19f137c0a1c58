#include "server/clasp_model_adapter.h"

#include <filesystem>
#include <fstream>

#include "common/checksum.h"

#ifdef CLASP_HAVE_RENDER
#include <opencv2/imgcodecs.hpp>

#include "sim/render/frame_encoder.h"
#include "sim/state.h"
#endif

namespace clasp::server {

#ifdef CLASP_HAVE_RENDER
// One encoder behind a mutex: its thread-safety is not promised by sim/render.
struct ClaspModelAdapter::Frames {
  std::mutex mu;
  sim::render::FrameEncoder encoder;
};
#else
struct ClaspModelAdapter::Frames {};
#endif

namespace {
// "<file name>@<crc32c of the file>", so status shows exactly which checkpoint is served.
std::string file_version(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> buf(1 << 20);
  uint32_t crc = 0;
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    crc = crc32c(buf.data(), static_cast<size_t>(in.gcount()), crc);
  }
  char hex[16];
  std::snprintf(hex, sizeof hex, "%08x", crc);
  return std::filesystem::path(path).filename().string() + "@" + hex;
}

api::Embedding to_api(models::GaussianEmbedding&& g) { return {std::move(g.mean), std::move(g.sigma)}; }
}  // namespace

ClaspModelAdapter::ClaspModelAdapter(const std::string& path)
    : model_(models::ClaspModel::load(path)), version_(file_version(path)) {
#ifdef CLASP_HAVE_RENDER
  if (model_.feature_dim() == sim::kStateDim) frames_ = std::make_unique<Frames>();
#endif
}

ClaspModelAdapter::~ClaspModelAdapter() = default;

api::Embedding ClaspModelAdapter::encode_text(std::string_view text) { return to_api(model_.encode_text(text)); }

api::Embedding ClaspModelAdapter::encode_behaviour(std::span<const float> features, std::span<const float> actions,
                                                   uint32_t steps) {
  return to_api(model_.encode_behaviour(features, actions, static_cast<int>(steps)));
}

std::vector<float> ClaspModelAdapter::encode_frames(const std::vector<std::vector<uint8_t>>& frames) {
#ifdef CLASP_HAVE_RENDER
  CLASP_CHECK_CODE(frames_ != nullptr, ErrorCode::kUnsupported,
                   "this model's features are not frame-encoder features: send per-step features");
  const size_t f = static_cast<size_t>(model_.feature_dim());
  std::vector<float> out(frames.size() * f);
  std::lock_guard lock(frames_->mu);
  for (size_t i = 0; i < frames.size(); ++i) {
    const cv::Mat img = cv::imdecode(cv::Mat(1, static_cast<int>(frames[i].size()), CV_8UC1,
                                             const_cast<uint8_t*>(frames[i].data())),
                                     cv::IMREAD_COLOR);
    CLASP_CHECK(!img.empty(), "frame ", i, " is not a decodable PNG/JPEG image");
    frames_->encoder.encode(img, std::span<float>(out.data() + i * f, f));
  }
  return out;
#else
  return Model::encode_frames(frames);
#endif
}

}  // namespace clasp::server
