// An in-process daemon for client-side tests: the service core over the deterministic TestModel
// (tests/server/test_engine.h) and an in-memory exact store, behind a DdsServer on a loopback
// domain of this run's own (tests/server/dds_domain.h), and a client options struct to reach it.
#pragma once

#include <memory>

#include "client/client.h"
#include "server/dds_server.h"
#include "server/service.h"
#include "tests/server/dds_domain.h"
#include "tests/server/test_engine.h"
#include "tests/support/engine_doubles.h"

namespace clasp::server::testing {

struct LoopbackDaemon {
  /// `salt` picks the domain (distinct per test); `feature_dim` the TestModel's input width.
  explicit LoopbackDaemon(int salt, uint32_t feature_dim = 4)
      : domain(clasp::testing::unique_domain(salt)), model(feature_dim, 4), store(4, ""),
        service(model, store, {}) {
    DdsServerOptions o;
    o.domain = domain;
    server = std::make_unique<DdsServer>(service, o);
  }
  client::ClientOptions client_options(double timeout_s = 10) const {
    client::ClientOptions o;
    o.domain = domain;
    o.timeout_s = timeout_s;
    return o;
  }

  int domain;
  TestModel model;
  ExactLogStore store;
  Service service;
  std::unique_ptr<DdsServer> server;
};

}  // namespace clasp::server::testing
