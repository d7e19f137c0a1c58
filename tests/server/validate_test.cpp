#include "server/validate.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "common/error.h"
#include "tests/server/test_engine.h"

namespace clasp::server {
namespace {

using testing::make_trajectory;

template <typename Fn>
std::string invalid_message(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    return e.what();
  }
  ADD_FAILURE() << "no error thrown";
  return "";
}

TEST(Validate, TextRules) {
  Limits l;
  EXPECT_NO_THROW(validate_text("push the red moon", l, "query"));
  EXPECT_NE(invalid_message([&] { validate_text("", l, "query"); }).find("empty"), std::string::npos);
  EXPECT_NE(invalid_message([&] { validate_text(" \t\n", l, "query"); }).find("whitespace"), std::string::npos);
  EXPECT_NE(invalid_message([&] { validate_text(std::string(l.max_text_bytes + 1, 'a'), l, "query"); }).find("limit"),
            std::string::npos);
  EXPECT_NE(invalid_message([&] { validate_text("bad \xff utf8", l, "query"); }).find("UTF-8"), std::string::npos);
  EXPECT_NE(invalid_message([&] { validate_text(std::string("nul\0x", 5), l, "query"); }).find("NUL"),
            std::string::npos);
  EXPECT_NO_THROW(validate_text("caf\xc3\xa9", l, "query"));  // é
}

TEST(Validate, TrajectoryShapesAndValues) {
  Limits l;
  const uint32_t F = 4;
  EXPECT_NO_THROW(validate_trajectory(make_trajectory(3, F, 0.5f), l, F));
  auto t = make_trajectory(3, F, 0.5f);
  t.features[5] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(invalid_message([&] { validate_trajectory(t, l, F); }).find("not finite"), std::string::npos);
  t = make_trajectory(3, F, 0.5f);
  t.actions[1] = std::numeric_limits<float>::infinity();
  EXPECT_NE(invalid_message([&] { validate_trajectory(t, l, F); }).find("action"), std::string::npos);
  t = make_trajectory(3, F + 1, 0.5f);
  EXPECT_NE(invalid_message([&] { validate_trajectory(t, l, F); }).find("width"), std::string::npos);
  t = make_trajectory(3, F, 0.5f);
  t.features.pop_back();
  EXPECT_NE(invalid_message([&] { validate_trajectory(t, l, F); }).find("steps x feature_dim"), std::string::npos);
  t = make_trajectory(3, F, 0.5f);
  t.actions.pop_back();
  EXPECT_NE(invalid_message([&] { validate_trajectory(t, l, F); }).find("steps x 2"), std::string::npos);
  t = make_trajectory(l.max_steps + 1, F, 0.5f);
  EXPECT_NE(invalid_message([&] { validate_trajectory(t, l, F); }).find("limit"), std::string::npos);
  api::Trajectory empty;
  EXPECT_NE(invalid_message([&] { validate_trajectory(empty, l, F); }).find("no steps"), std::string::npos);
  t = make_trajectory(2, F, 0.5f);
  t.frames = {{1, 2}, {3, 4}};
  EXPECT_NE(invalid_message([&] { validate_trajectory(t, l, F); }).find("both"), std::string::npos);
  api::Trajectory frames;
  frames.steps = 2;
  frames.actions.assign(4, 0.f);
  frames.frames = {{1, 2, 3}, {}};
  EXPECT_NE(invalid_message([&] { validate_trajectory(frames, l, F); }).find("frame 1 is empty"), std::string::npos);
  frames.frames = {{1, 2, 3}};
  EXPECT_NE(invalid_message([&] { validate_trajectory(frames, l, F); }).find("1 frames for 2 steps"), std::string::npos);
  frames.frames = {{1}, std::vector<uint8_t>(l.max_frame_bytes + 1, 0)};
  EXPECT_NE(invalid_message([&] { validate_trajectory(frames, l, F); }).find("limit"), std::string::npos);
}

TEST(Validate, RetrieveKAndEmbedding) {
  Limits l;
  api::RetrieveRequest r;
  r.text = "push";
  r.k = 0;
  EXPECT_NE(invalid_message([&] { validate(r, l, 4, 4); }).find("k = 0"), std::string::npos);
  r.k = l.max_k + 1;
  EXPECT_NE(invalid_message([&] { validate(r, l, 4, 4); }).find("outside"), std::string::npos);
  r.k = 5;
  EXPECT_NO_THROW(validate(r, l, 4, 4));
  r.kind = api::QueryKind::kEmbedding;
  r.embedding = {{1, 2, 3}, {1, 1, 1}};
  EXPECT_NE(invalid_message([&] { validate(r, l, 4, 4); }).find("expected 4"), std::string::npos);
  r.embedding = {{1, 2, 3, 4}, {1, 1, 0, 1}};
  EXPECT_NE(invalid_message([&] { validate(r, l, 4, 4); }).find("sigma"), std::string::npos);
  r.embedding = {{1, 2, std::nanf(""), 4}, {1, 1, 1, 1}};
  EXPECT_NE(invalid_message([&] { validate(r, l, 4, 4); }).find("not finite"), std::string::npos);
  r.kind = static_cast<api::QueryKind>(9);
  EXPECT_NE(invalid_message([&] { validate(r, l, 4, 4); }).find("unknown query kind"), std::string::npos);
}

TEST(Validate, CaptionRanges) {
  Limits l;
  api::CaptionRequest c;
  c.behaviour_id = 3;
  EXPECT_NO_THROW(validate(c, l, 4));
  c.beam = 0;
  EXPECT_NE(invalid_message([&] { validate(c, l, 4); }).find("beam"), std::string::npos);
  c.beam = 64;  // Table II's width (docs/captioning.md) is served by default
  EXPECT_NO_THROW(validate(c, l, 4));
  c.beam = l.max_beam + 1;
  EXPECT_NE(invalid_message([&] { validate(c, l, 4); }).find("beam"), std::string::npos);
  c.beam = 2;
  c.n_best = 3;
  EXPECT_NE(invalid_message([&] { validate(c, l, 4); }).find("n_best"), std::string::npos);
  c.n_best = 1;
  c.max_length = l.max_caption_length + 1;
  EXPECT_NE(invalid_message([&] { validate(c, l, 4); }).find("max_length"), std::string::npos);
}

// Every limit of the table (idl/limits.h) at its edge: the limit itself is served, one past it is
// refused with a message naming the field.
TEST(Validate, EveryLimitAtAndPastItsEdge) {
  Limits l;
  const uint32_t F = 4;
  auto expect_refused = [](auto&& fn, const std::string& field) {
    const std::string message = invalid_message(fn);
    EXPECT_NE(message.find(field), std::string::npos) << message;
  };
  // Text and labels.
  EXPECT_NO_THROW(validate_text(std::string(l.max_text_bytes, 'a'), l, "query text"));
  api::RetrieveRequest r;
  r.text = "push";
  r.label_prefix = std::string(l.max_label_bytes, 'x');
  EXPECT_NO_THROW(validate(r, l, F, 4));
  r.label_prefix.push_back('x');
  expect_refused([&] { validate(r, l, F, 4); }, "label_prefix");
  r.label_prefix.clear();
  api::IngestRequest in;
  in.behaviour = make_trajectory(2, F, 0.f);
  in.label = std::string(l.max_label_bytes, 'x');
  EXPECT_NO_THROW(validate(in, l, F));
  in.label.push_back('x');
  expect_refused([&] { validate(in, l, F); }, "label");
  // k.
  for (uint32_t k : {1u, l.max_k}) {
    r.k = k;
    EXPECT_NO_THROW(validate(r, l, F, 4)) << k;
  }
  r.k = l.max_k + 1;
  expect_refused([&] { validate(r, l, F, 4); }, "k = 1001 is outside 1..1000");
  // Steps.
  EXPECT_NO_THROW(validate_trajectory(make_trajectory(l.max_steps, F, 0.f), l, F));
  expect_refused([&] { validate_trajectory(make_trajectory(l.max_steps + 1, F, 0.f), l, F); }, "steps");
  // Frames: one frame, and all of them.
  api::Trajectory frames;
  frames.steps = 2;
  frames.actions.assign(4, 0.f);
  frames.frames = {std::vector<uint8_t>(l.max_frame_bytes, 1), {1}};
  EXPECT_NO_THROW(validate_trajectory(frames, l, F));
  Limits small;
  small.max_total_frame_bytes = 6;
  frames.frames = {{1, 2, 3}, {4, 5, 6}};
  EXPECT_NO_THROW(validate_trajectory(frames, small, F));
  frames.frames[1].push_back(7);
  expect_refused([&] { validate_trajectory(frames, small, F); }, "frames total 7 bytes");
  // Caption: beam, n_best (bounded by the beam and by max_n_best), max_length.
  api::CaptionRequest c;
  c.behaviour_id = 1;
  c.beam = l.max_beam;
  c.n_best = l.max_n_best;
  c.max_length = l.max_caption_length;
  EXPECT_NO_THROW(validate(c, l, F));
  c.beam = l.max_beam + 1;
  expect_refused([&] { validate(c, l, F); }, "beam = 65 is outside 1..64");
  c.beam = l.max_beam;
  c.n_best = l.max_n_best + 1;  // within the beam, over the limit
  expect_refused([&] { validate(c, l, F); }, "n_best = 17 is outside 1..16 (max_n_best)");
  c.n_best = 0;
  expect_refused([&] { validate(c, l, F); }, "n_best = 0");
  c.beam = 4;
  c.n_best = 4;
  EXPECT_NO_THROW(validate(c, l, F));
  c.n_best = 5;
  expect_refused([&] { validate(c, l, F); }, "n_best = 5 is outside 1..4 (the beam)");
  c.n_best = 1;
  c.max_length = l.max_caption_length + 1;
  expect_refused([&] { validate(c, l, F); }, "max_length = 65 is outside 1..64");
  c.max_length = 0;
  expect_refused([&] { validate(c, l, F); }, "max_length = 0");
}

// The defaults a request carries (and the CLI sends) are within the default limits.
TEST(Validate, DefaultRequestsPass) {
  Limits l;
  api::RetrieveRequest r;
  r.text = "push the red moon";
  EXPECT_EQ(r.k, api::kRequestDefaults.k);
  EXPECT_NO_THROW(validate(r, l, 4, 4));
  api::CaptionRequest c;
  EXPECT_EQ(c.beam, api::kRequestDefaults.beam);
  EXPECT_EQ(c.n_best, api::kRequestDefaults.n_best);
  EXPECT_EQ(c.max_length, api::kRequestDefaults.max_length);
  EXPECT_NO_THROW(validate(c, l, 4));
}

TEST(Validate, LimitsMustEachAdmitAValue) {
  EXPECT_NO_THROW(validate_limits(Limits{}));
  Limits l;
  l.max_n_best = 0;
  EXPECT_NE(invalid_message([&] { validate_limits(l); }).find("limits.max_n_best"), std::string::npos);
  l = Limits{};
  l.max_total_frame_bytes = 0;
  EXPECT_NE(invalid_message([&] { validate_limits(l); }).find("limits.max_total_frame_bytes"), std::string::npos);
}

}  // namespace
}  // namespace clasp::server
