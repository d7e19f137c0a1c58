#include "server/engines.h"

#include <filesystem>

#include "server/standin.h"

namespace clasp::server {

std::unique_ptr<Model> make_model(const ServerConfig& config) {
  if (config.model.rfind("standin:", 0) == 0) return StandinModel::from_spec(config.model);
  CLASP_CHECK_CODE(std::filesystem::exists(config.model), ErrorCode::kNotFound, "model file '", config.model,
                   "' does not exist");
  throw Error(ErrorCode::kUnsupported, "this build has no ClaspModel loader yet (models/ is not linked); use "
                                       "\"model\": \"standin:F:D\"");
}

std::unique_ptr<Store> make_store(const ServerConfig& config, const Model& model) {
  if (config.index_type == "log") return std::make_unique<LogStore>(model.embed_dim(), config.index_dir);
  throw Error(ErrorCode::kUnsupported, "unknown index type '" + config.index_type + "' (this build offers: log)");
}

}  // namespace clasp::server
