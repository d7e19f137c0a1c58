#include "server/daemon.h"

#include <pthread.h>
#include <signal.h>

#include <cstdio>

#include <spdlog/spdlog.h>

#include "server/dds_server.h"
#include "server/engine_factory.h"
#include "server/service.h"

namespace clasp::server {

int run_daemon(const ServerConfig& config) {
  // Signals are taken synchronously by sigwait below; every thread started later inherits the mask.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);

  spdlog::set_level(spdlog::level::from_str(config.log_level));
  auto model = make_model(config);
  auto store = make_store(config, *model);
  spdlog::info("model {} (F={}, D={}), index {} with {} behaviours", model->version(), model->feature_dim(),
               model->embed_dim(), store->version(), store->size());
  ServiceOptions so;
  so.limits = config.limits;
  so.shard = config.shard;
  so.num_shards = config.num_shards;
  so.server_id = config.server_id;
  so.default_score = config.score;
  Service service(*model, *store, so);
  DdsServer server(service, config.dds);
  std::printf("clasp-server ready id=%s domain=%d shard=%u/%u size=%llu\n", config.server_id.c_str(), server.domain(),
              config.shard, config.num_shards, static_cast<unsigned long long>(store->size()));
  std::fflush(stdout);

  int sig = 0;
  sigwait(&set, &sig);
  spdlog::info("signal {} received: shutting down", sig == SIGINT ? "SIGINT" : "SIGTERM");
  server.stop();
  return 0;
}

}  // namespace clasp::server
