// idl/convert: every plain API struct survives to_wire -> CDR bytes -> from_wire unchanged, the
// transport's header fields are left alone, and codes a newer peer may send are not trusted.
#include "idl/convert.h"

#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "CaptionPubSubTypes.h"
#include "IngestPubSubTypes.h"
#include "RetrievalPubSubTypes.h"
#include "StatusPubSubTypes.h"

namespace clasp::wire {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

// Serialises `in` with the generated type support and reads it back: the bytes a peer receives.
template <typename PubSub, typename Wire>
Wire through_cdr(const Wire& in) {
  PubSub type;
  Wire copy = in;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&copy)());
  EXPECT_TRUE(type.serialize(&copy, &payload));
  Wire out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

api::ReplyInfo sample_info(api::Status s) {
  api::ReplyInfo info;
  info.status = s;
  info.message = s == api::Status::kOk ? "" : "k must be >= 1";
  info.server_id = "clasp-shard-2";
  info.shard = 2;
  info.num_shards = 3;
  info.service_us = 123456789012ull;
  return info;
}

void expect_info_eq(const api::ReplyInfo& a, const api::ReplyInfo& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.server_id, b.server_id);
  EXPECT_EQ(a.shard, b.shard);
  EXPECT_EQ(a.num_shards, b.num_shards);
  EXPECT_EQ(a.service_us, b.service_us);
}

api::Trajectory feature_trajectory() {
  api::Trajectory t;
  t.steps = 3;
  t.feature_dim = 2;
  t.features = {0.5f, -1.25f, 3.0f, 1e-7f, -0.0f, 42.0f};
  t.actions = {0.1f, -0.2f, 0.3f, -0.4f, 0.5f, -0.6f};
  return t;
}

api::Trajectory frame_trajectory() {
  api::Trajectory t;
  t.steps = 2;
  t.feature_dim = 0;
  t.frames = {{0x89, 'P', 'N', 'G', 0x00, 0xff}, {0xff, 0xd8, 0xff}};
  t.actions = {1.0f, 2.0f, -3.0f, -4.0f};
  return t;
}

void expect_traj_eq(const api::Trajectory& a, const api::Trajectory& b) {
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.feature_dim, b.feature_dim);
  EXPECT_EQ(a.features, b.features);
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.actions, b.actions);
}

TEST(Convert, StatusCodesMatchErrorCodesAndNames) {
  const std::pair<api::Status, const char*> all[] = {
      {api::Status::kOk, "ok"},           {api::Status::kInvalidArgument, "invalid_argument"},
      {api::Status::kNotFound, "not_found"}, {api::Status::kCorrupt, "corrupt"},
      {api::Status::kUnsupported, "unsupported"}, {api::Status::kIo, "io"},
      {api::Status::kBusy, "busy"},       {api::Status::kInternal, "internal"}};
  for (const auto& [s, name] : all) {
    EXPECT_EQ(from_wire(to_wire(s)), s);
    EXPECT_STREQ(api::status_name(s), name);
  }
  // The wire enum's order is the protocol: values must never shift.
  EXPECT_EQ(to_wire(api::Status::kOk), clasp_wire::STATUS_OK);
  EXPECT_EQ(to_wire(api::Status::kBusy), clasp_wire::STATUS_BUSY);
  EXPECT_EQ(to_wire(api::Status::kInternal), clasp_wire::STATUS_INTERNAL);
  EXPECT_EQ(api::status_from(ErrorCode::kInvalidArgument), api::Status::kInvalidArgument);
  EXPECT_EQ(api::status_from(ErrorCode::kCorrupt), api::Status::kCorrupt);
  EXPECT_EQ(api::status_from(ErrorCode::kBusy), api::Status::kBusy);
  EXPECT_STREQ(api::status_name(static_cast<api::Status>(99)), "unknown");
}

TEST(Convert, UnknownWireStatusIsReportedAsInternal) {
  EXPECT_EQ(from_wire(static_cast<clasp_wire::StatusCode>(8)), api::Status::kInternal);
  EXPECT_EQ(from_wire(static_cast<clasp_wire::StatusCode>(1000)), api::Status::kInternal);
  EXPECT_EQ(from_wire(static_cast<clasp_wire::StatusCode>(-1)), api::Status::kInternal);
}

TEST(Convert, ReplyInfoLeavesClientAndRequestIdsAlone) {
  clasp_wire::ReplyHeader h;
  h.client_id("client-7");
  h.request_id(99);
  const api::ReplyInfo info = sample_info(api::Status::kNotFound);
  to_wire(info, h);
  EXPECT_EQ(h.client_id(), "client-7");
  EXPECT_EQ(h.request_id(), 99u);
  EXPECT_EQ(h.status(), clasp_wire::STATUS_NOT_FOUND);
  EXPECT_EQ(h.message(), "k must be >= 1");
  expect_info_eq(from_wire(h), info);
}

TEST(Convert, TrajectoryWithFeaturesOrFramesRoundTripsThroughCdr) {
  for (const api::Trajectory& t : {feature_trajectory(), frame_trajectory()}) {
    clasp_wire::Trajectory w;
    to_wire(t, w);
    EXPECT_EQ(w.frames().size(), t.frames.size());
    expect_traj_eq(from_wire(w), t);
    // Trajectory is nested in every request; go through a request's bytes.
    clasp_wire::IngestRequest req;
    to_wire(t, req.behaviour());
    expect_traj_eq(from_wire(through_cdr<clasp_wire::IngestRequestPubSubType>(req).behaviour()), t);
  }
}

TEST(Convert, ShapesPassVerbatimForTheServiceToValidate) {
  // The converter copies; rejecting a features vector that is not steps x feature_dim is the
  // service's job (server/validate), so an inconsistent shape must arrive exactly as sent.
  api::Trajectory t;
  t.steps = 5;
  t.feature_dim = 3;
  t.features = {1.0f, 2.0f};
  t.actions = {std::numeric_limits<float>::quiet_NaN()};
  clasp_wire::Trajectory w;
  to_wire(t, w);
  const api::Trajectory back = from_wire(w);
  EXPECT_EQ(back.steps, 5u);
  EXPECT_EQ(back.feature_dim, 3u);
  EXPECT_EQ(back.features, t.features);
  ASSERT_EQ(back.actions.size(), 1u);
  EXPECT_TRUE(std::isnan(back.actions[0]));
}

TEST(Convert, RetrieveRequestRoundTripsEveryKind) {
  for (auto kind : {api::QueryKind::kText, api::QueryKind::kBehaviour, api::QueryKind::kEmbedding}) {
    api::RetrieveRequest in;
    in.kind = kind;
    in.text = "push the red block left";
    in.behaviour = feature_trajectory();
    in.embedding.mean = {0.25f, -0.5f, 0.75f};
    in.embedding.sigma = {0.1f, 0.2f, 0.3f};
    in.k = 17;
    in.score = "expected_likelihood";
    in.label_prefix = "push/";
    clasp_wire::RetrieveRequest w;
    w.header().client_id("c");
    to_wire(in, w);
    const auto out = from_wire(through_cdr<clasp_wire::RetrieveRequestPubSubType>(w));
    EXPECT_EQ(out.kind, kind);
    EXPECT_EQ(out.text, in.text);
    expect_traj_eq(out.behaviour, in.behaviour);
    EXPECT_EQ(out.embedding.mean, in.embedding.mean);
    EXPECT_EQ(out.embedding.sigma, in.embedding.sigma);
    EXPECT_EQ(out.k, 17u);
    EXPECT_EQ(out.score, in.score);
    EXPECT_EQ(out.label_prefix, in.label_prefix);
  }
}

TEST(Convert, RetrieveReplyKeepsHitOrder) {
  api::RetrieveReply in;
  in.info = sample_info(api::Status::kOk);
  in.hits = {{7, 0.9f, "push/red", "push red"}, {3, 0.9f, "", ""}, {1ull << 40, -2.5f, "l", "i"}};
  clasp_wire::RetrieveReply w;
  to_wire(in, w);
  ASSERT_EQ(w.hits().size(), 3u);
  EXPECT_EQ(w.hits()[2].id(), 1ull << 40);
  const auto out = from_wire(through_cdr<clasp_wire::RetrieveReplyPubSubType>(w));
  expect_info_eq(out.info, in.info);
  EXPECT_EQ(out.hits, in.hits);
  // An empty reply stays empty (not one default hit).
  api::RetrieveReply none;
  clasp_wire::RetrieveReply wn;
  to_wire(none, wn);
  EXPECT_TRUE(from_wire(wn).hits.empty());
}

TEST(Convert, CaptionRequestAndReplyRoundTrip) {
  api::CaptionRequest in;
  in.behaviour_id = 0xfeedbeefcafeull;
  in.behaviour = frame_trajectory();
  in.beam = 8;
  in.n_best = 2;
  in.max_length = 31;
  clasp_wire::CaptionRequest w;
  to_wire(in, w);
  const auto out = from_wire(through_cdr<clasp_wire::CaptionRequestPubSubType>(w));
  EXPECT_EQ(out.behaviour_id, in.behaviour_id);
  expect_traj_eq(out.behaviour, in.behaviour);
  EXPECT_EQ(out.beam, 8u);
  EXPECT_EQ(out.n_best, 2u);
  EXPECT_EQ(out.max_length, 31u);

  api::CaptionReply rep;
  rep.info = sample_info(api::Status::kUnsupported);
  rep.captions = {{"push the red block", -1.5f}, {"push the block", -2.25f}};
  clasp_wire::CaptionReply wr;
  to_wire(rep, wr);
  const auto back = from_wire(through_cdr<clasp_wire::CaptionReplyPubSubType>(wr));
  expect_info_eq(back.info, rep.info);
  EXPECT_EQ(back.captions, rep.captions);
}

TEST(Convert, IngestRequestAndReplyRoundTrip) {
  api::IngestRequest in;
  in.shard = 4;
  in.behaviour = feature_trajectory();
  in.instruction = "move the green circle to the top";
  in.label = "move/green/top";
  clasp_wire::IngestRequest w;
  to_wire(in, w);
  const auto out = from_wire(through_cdr<clasp_wire::IngestRequestPubSubType>(w));
  EXPECT_EQ(out.shard, 4u);
  expect_traj_eq(out.behaviour, in.behaviour);
  EXPECT_EQ(out.instruction, in.instruction);
  EXPECT_EQ(out.label, in.label);

  for (bool durable : {false, true}) {
    api::IngestReply rep;
    rep.info = sample_info(api::Status::kBusy);
    rep.id = (3ull << 48) | 12345;
    rep.durable = durable;
    clasp_wire::IngestReply wr;
    to_wire(rep, wr);
    const auto back = from_wire(through_cdr<clasp_wire::IngestReplyPubSubType>(wr));
    expect_info_eq(back.info, rep.info);
    EXPECT_EQ(back.id, rep.id);
    EXPECT_EQ(back.durable, durable);
  }
}

TEST(Convert, StatusReplyCarriesEveryCounter) {
  api::StatusReply in;
  in.info = sample_info(api::Status::kOk);
  api::ServerStatus& s = in.status;
  s.server_id = "clasp-0";
  s.shard = 1;
  s.num_shards = 2;
  s.model_version = "clasp-v3 sha 1a2b";
  s.index_version = "flat-7";
  s.index_size = 5000000000ull;
  s.embed_dim = 64;
  s.feature_dim = 38;
  s.queue_depth = 3;
  s.queue_capacity = 256;
  s.workers = 2;
  s.served = 1ull << 33;
  s.rejected_busy = 11;
  s.failed = 5;
  s.p50_us = 812.5f;
  s.p99_us = 9031.25f;
  s.uptime_s = 86400.125;
  clasp_wire::StatusReply w;
  to_wire(in, w);
  const auto out = from_wire(through_cdr<clasp_wire::StatusReplyPubSubType>(w));
  expect_info_eq(out.info, in.info);
  const api::ServerStatus& o = out.status;
  EXPECT_EQ(o.server_id, s.server_id);
  EXPECT_EQ(o.shard, s.shard);
  EXPECT_EQ(o.num_shards, s.num_shards);
  EXPECT_EQ(o.model_version, s.model_version);
  EXPECT_EQ(o.index_version, s.index_version);
  EXPECT_EQ(o.index_size, s.index_size);
  EXPECT_EQ(o.embed_dim, s.embed_dim);
  EXPECT_EQ(o.feature_dim, s.feature_dim);
  EXPECT_EQ(o.queue_depth, s.queue_depth);
  EXPECT_EQ(o.queue_capacity, s.queue_capacity);
  EXPECT_EQ(o.workers, s.workers);
  EXPECT_EQ(o.served, s.served);
  EXPECT_EQ(o.rejected_busy, s.rejected_busy);
  EXPECT_EQ(o.failed, s.failed);
  EXPECT_EQ(o.p50_us, s.p50_us);
  EXPECT_EQ(o.p99_us, s.p99_us);
  EXPECT_EQ(o.uptime_s, s.uptime_s);
}

TEST(Convert, TruncatedCdrIsRejectedNotReadPastTheEnd) {
  api::IngestRequest in;
  in.behaviour = frame_trajectory();
  in.instruction = "a fairly long instruction so that the tail is a string";
  clasp_wire::IngestRequest w;
  to_wire(in, w);
  clasp_wire::IngestRequestPubSubType type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&w)());
  ASSERT_TRUE(type.serialize(&w, &payload));
  ASSERT_GT(payload.length, 24u);
  // Cut the sample short: the generated type support must fail rather than invent the tail.
  SerializedPayload_t cut(payload.length);
  std::memcpy(cut.data, payload.data, payload.length / 2);
  cut.length = payload.length / 2;
  cut.max_size = cut.length;
  clasp_wire::IngestRequest out;
  EXPECT_FALSE(type.deserialize(&cut, &out));
}

}  // namespace
}  // namespace clasp::wire
