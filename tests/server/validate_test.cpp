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
  c.beam = 64;  // Table II's width (docs/captioning.md, "Session 16") is served by default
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

}  // namespace
}  // namespace clasp::server
