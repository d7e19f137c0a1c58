// Builds the two engines a daemon serves from its config: the Model (server/clasp_model_adapter.h
// over a trained ClaspModel file and, if configured, its captioning heads) and the Store
// (server/index_store.h over index/, durable when an index directory is given).
#pragma once

#include <memory>

#include "server/config.h"
#include "server/engine.h"

namespace clasp::server {

/// Loads the model file `config.model` and the heads `config.captioner` ("" = none); throws
/// kNotFound naming a missing file, or the loader's error for a bad one.
std::unique_ptr<Model> make_model(const ServerConfig& config);
/// Opens (or creates) the index `config.index_type` in `config.index_dir` ("" = memory only).
std::unique_ptr<Store> make_store(const ServerConfig& config, const Model& model);

}  // namespace clasp::server
