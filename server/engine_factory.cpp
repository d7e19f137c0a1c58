#include "server/engine_factory.h"

#include <filesystem>

#include "server/clasp_model_adapter.h"
#include "server/index_store.h"

namespace clasp::server {

std::unique_ptr<Model> make_model(const ServerConfig& config) {
  CLASP_CHECK_CODE(std::filesystem::exists(config.model), ErrorCode::kNotFound, "model file '", config.model,
                   "' does not exist");
  CLASP_CHECK_CODE(config.captioner.empty() || std::filesystem::exists(config.captioner), ErrorCode::kNotFound,
                   "captioner file '", config.captioner, "' does not exist");
  return std::make_unique<ClaspModelAdapter>(config.model, config.captioner);
}

std::unique_ptr<Store> make_store(const ServerConfig& config, const Model& model) {
  return std::make_unique<IndexStore>(config.index_type, model.embed_dim(), config.index_dir);
}

}  // namespace clasp::server
