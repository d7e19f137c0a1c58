#include "server/engines.h"

#include <filesystem>

#include "server/standin.h"
#ifdef CLASP_HAVE_INDEX
#include "server/index_store.h"
#endif
#ifdef CLASP_HAVE_MODELS
#include "server/clasp_model_adapter.h"
#endif

namespace clasp::server {

std::unique_ptr<Model> make_model(const ServerConfig& config) {
  if (config.model.rfind("standin:", 0) == 0) return StandinModel::from_spec(config.model);
  CLASP_CHECK_CODE(std::filesystem::exists(config.model), ErrorCode::kNotFound, "model file '", config.model,
                   "' does not exist");
#ifdef CLASP_HAVE_MODELS
  return std::make_unique<ClaspModelAdapter>(config.model);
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
