#include "sim/render_features.h"

#include "common/error.h"

#ifdef CLASP_HAVE_RENDER
#include <opencv2/imgcodecs.hpp>

#include "sim/render/frame_encoder.h"
#include "sim/render/renderer.h"
#endif

namespace clasp::sim {

#ifdef CLASP_HAVE_RENDER
namespace {

class RenderedFeatures final : public FeatureSource {
 public:
  int dim() const override { return kStateDim; }
  std::string name() const override { return "frame_encoder"; }
  void encode(const BoardState& s, std::span<float> out, std::vector<uint8_t>* png) override {
    renderer_.render(s, bgr_);
    encoder_.encode(bgr_, out);
    if (png) {
      CLASP_CHECK_CODE(cv::imencode(".png", bgr_, *png), ErrorCode::kIo, "PNG encoding failed");
    }
  }

 private:
  render::Renderer renderer_;
  render::FrameEncoder encoder_;
  cv::Mat bgr_;  // reused: per-frame temporaries cost page faults (render.md gotcha 7)
};

}  // namespace

bool have_renderer() { return true; }
std::unique_ptr<FeatureSource> make_rendered_features() { return std::make_unique<RenderedFeatures>(); }
#else
bool have_renderer() { return false; }
std::unique_ptr<FeatureSource> make_rendered_features() {
  CLASP_CHECK_CODE(false, ErrorCode::kUnsupported,
                   "this build has no renderer (sim/render, target clasp_render): frames are unavailable");
  return nullptr;
}
#endif

}  // namespace clasp::sim
