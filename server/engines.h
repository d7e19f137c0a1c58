// Builds the Model and Store a config names: the stand-ins (server/standin.h) now; the adapters to
// models/ClaspModel and the index/ factory join here as those modules land.
#pragma once

#include <memory>

#include "server/config.h"
#include "server/engine.h"

namespace clasp::server {

/// Loads the model named by `config.model`; throws kNotFound/kUnsupported with the reason.
std::unique_ptr<Model> make_model(const ServerConfig& config);
/// Opens (or creates) the store named by `config.index_type` in `config.index_dir`.
std::unique_ptr<Store> make_store(const ServerConfig& config, const Model& model);

}  // namespace clasp::server
