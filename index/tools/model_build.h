// Building an index from the trained model and a dataset (clasp-index build --model M --data DIR).
// Compiled only when the models and sim modules are configured (CLASP_INDEX_WITH_MODELS).
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "index/index.h"

namespace clasp::index::tools {

/// True when this build can encode datasets (models + sim linked in).
bool have_model_support();

/// Encodes every episode of the dataset in `data_dir` (sim/episode_io.h load_dataset) with the
/// model file: per episode a behaviour item (id 2*episode.id; metadata episode "<split>/<id>")
/// and a text item for its instruction (id 2*episode.id + 1); both labelled with the episode's
/// SemanticLabel::key(). Throws kUnsupported when built without model support.
std::vector<Item> encode_dataset(const std::string& model_path, const std::string& data_dir, std::ostream& log);

}  // namespace clasp::index::tools
