// The thin DDS layer over server/service.h: one participant (loopback recipe or a shipped XML
// profile), a Replier per service (rq/clasp/<Svc>Request -> rr/clasp/<Svc>Reply), a bounded work
// queue drained by a worker pool, and a control thread that answers status requests and "busy"
// rejections so those stay fast while the workers are saturated. The Fast DDS listener threads
// only convert-free enqueue (gotcha G4). Health (api::ServerStatus) goes out on rt/clasp/health
// every health_period_s.
//
// Shutdown (stop()): stop taking requests, let the workers finish everything already queued,
// answer the rest, flush the store, then delete the DDS entities (G2 order).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "idl/api.h"
#include "server/latency_stats.h"
#include "server/service.h"
#include "server/work_queue.h"

namespace clasp::server {

struct DdsServerOptions {
  int domain = -1;                 // -1: $CLASP_DDS_DOMAIN, else 0
  std::string profile;             // Fast DDS XML with a clasp_participant profile; "" = built-in loopback
  uint32_t workers = 2;            // worker threads computing replies
  uint32_t queue_capacity = 256;   // queued requests beyond which new ones get a "busy" reply
  double health_period_s = 1.0;    // 0 disables the health topic
  uint32_t reply_lanes = api::kReplyLanes;  // clients must use the same (idl/endpoint.h)
};

class DdsServer {
 public:
  /// Joins the domain and starts serving `service` (which must outlive this object).
  DdsServer(Service& service, DdsServerOptions options);
  ~DdsServer();
  DdsServer(const DdsServer&) = delete;
  DdsServer& operator=(const DdsServer&) = delete;

  /// Graceful stop (see the file comment). Idempotent.
  void stop();
  /// Full status: the service's plus queue depth, counters and latency percentiles.
  api::ServerStatus status() const;
  int domain() const { return domain_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Service& service_;
  DdsServerOptions options_;
  int domain_ = 0;
};

}  // namespace clasp::server
