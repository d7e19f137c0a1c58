#include "server/engines.h"

#include <filesystem>

#include <spdlog/spdlog.h>

#include "server/standin.h"
#ifdef CLASP_HAVE_INDEX
#include "server/index_store.h"
#endif
#ifdef CLASP_HAVE_MODELS
#include "server/clasp_model_adapter.h"
#endif

namespace clasp::server {

std::unique_ptr<Model> make_model(const ServerConfig& config) {
  if (config.model.rfind("standin:", 0) == 0) {
    // deploy/clasp.json names the shipped heads; `--model standin:F:D` on top of it must still start.
    if (!config.captioner.empty())
      spdlog::warn("captioner '{}' ignored: the stand-in model has no captioner", config.captioner);
    return StandinModel::from_spec(config.model);
  }
  CLASP_CHECK_CODE(std::filesystem::exists(config.model), ErrorCode::kNotFound, "model file '", config.model,
                   "' does not exist");
#ifdef CLASP_HAVE_MODELS
  CLASP_CHECK_CODE(config.captioner.empty() || std::filesystem::exists(config.captioner), ErrorCode::kNotFound,
                   "captioner file '", config.captioner, "' does not exist");
  return std::make_unique<ClaspModelAdapter>(config.model, config.captioner);
#else
  throw Error(ErrorCode::kUnsupported, "this build has no ClaspModel loader (models/ is not built); use "
                                       "\"model\": \"standin:F:D\"");
#endif
}

std::unique_ptr<Store> make_store(const ServerConfig& config, const Model& model) {
  if (config.index_type == "log") return std::make_unique<LogStore>(model.embed_dim(), config.index_dir);
#ifdef CLASP_HAVE_INDEX
  return std::make_unique<IndexStore>(config.index_type, model.embed_dim(), config.index_dir);
#else
  throw Error(ErrorCode::kUnsupported, "index type '" + config.index_type +
                                           "' needs index/, which this build lacks (offers: log)");
#endif
}

}  // namespace clasp::server
