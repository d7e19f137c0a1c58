// Features from pixels: render each state (sim/render Renderer), encode the frame back into the
// state-vector layout (FrameEncoder) and optionally keep the PNG. Built only when the clasp_render
// target exists (CLASP_HAVE_RENDER); clasp_sim itself stays render-free.
#pragma once

#include <memory>

#include "sim/generate.h"

namespace clasp::sim {

/// True when this build has the renderer and frame encoder.
bool have_renderer();
/// A FeatureSource that renders 320x180 frames and runs the frame encoder ("frame_encoder");
/// throws clasp::Error(kUnsupported) when built without clasp_render.
std::unique_ptr<FeatureSource> make_rendered_features();

}  // namespace clasp::sim
