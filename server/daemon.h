// The daemon's life cycle, shared by clasp-server's main and the e2e tests: build model, store,
// service and DDS server from a config, print one "ready" line on stdout, serve until SIGINT or
// SIGTERM, then stop gracefully (server/dds_server.h) and return the exit code.
#pragma once

#include "server/config.h"

namespace clasp::server {

/// Blocks SIGINT/SIGTERM in the calling thread (call before any thread starts), serves, returns 0
/// after a clean shutdown. Throws clasp::Error if the model, store or participant cannot be set up.
int run_daemon(const ServerConfig& config);

}  // namespace clasp::server
