// The engine factory: the daemon's model is a trained model file (with its captioning heads when a
// captioner is configured) and its store the real index; anything else is refused with an error
// naming the fault.
#include "server/engine_factory.h"

#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "common/error.h"
#include "sim/state.h"

namespace clasp::server {
namespace {

const std::string kShipped = std::string(CLASP_SOURCE_DIR) + "/deploy/data/clasp-default.model";

// The error of fn, or "" when it throws none (or not a clasp::Error of `code`).
template <typename Fn>
std::string error_of(Fn&& fn, ErrorCode code) {
  try {
    fn();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error thrown";
  return "";
}

TEST(EngineFactory, ServesTheShippedModelWithOrWithoutItsHeads) {
  ServerConfig c;
  c.model = kShipped;
  const auto plain = make_model(c);
  EXPECT_EQ(plain->feature_dim(), static_cast<uint32_t>(sim::kStateDim));
  EXPECT_GT(plain->embed_dim(), 0u);
  EXPECT_FALSE(plain->can_caption());
  EXPECT_NE(plain->version().find("clasp-default.model@"), std::string::npos) << plain->version();
  c.captioner = kShipped;  // the shipped file bundles its heads
  EXPECT_TRUE(make_model(c)->can_caption());
}

TEST(EngineFactory, RefusesMissingFilesAndNonModelSpecs) {
  ServerConfig c;
  c.model = "/nonexistent/clasp.model";
  EXPECT_NE(error_of([&] { make_model(c); }, ErrorCode::kNotFound).find("/nonexistent/clasp.model"),
            std::string::npos);
  // A spec of widths is no model: the daemon serves model files only (the hashing test double is
  // built in-process by the tests that want it).
  c.model = "hashing:8:16";
  EXPECT_NE(error_of([&] { make_model(c); }, ErrorCode::kNotFound).find("hashing:8:16"), std::string::npos);
  c.model = kShipped;
  c.captioner = "/nonexistent/heads";
  EXPECT_NE(error_of([&] { make_model(c); }, ErrorCode::kNotFound).find("captioner"), std::string::npos);
}

TEST(EngineFactory, StoreIsTheRealIndexDurableInItsDirectory) {
  ServerConfig c;
  c.model = kShipped;
  const auto model = make_model(c);
  const auto memory = make_store(c, *model);
  EXPECT_EQ(memory->size(), 0u);
  EXPECT_EQ(memory->version(), "Flat");
  EXPECT_EQ(memory->scores().front(), "cosine");

  const auto dir = std::filesystem::temp_directory_path() / ("clasp-factory-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  c.index_dir = dir.string();
  StoredEntry e;
  e.embedding = model->encode_text("push the red moon to the top left corner");
  e.label = "moon";
  EXPECT_EQ(make_store(c, *model)->add(e), 0u);
  const auto reopened = make_store(c, *model);
  ASSERT_EQ(reopened->size(), 1u);
  EXPECT_EQ(reopened->get(0)->label, "moon");
  std::filesystem::remove_all(dir);

  c.index_dir = "";
  c.index_type = "log";  // the exact test store is not an index type of the daemon
  EXPECT_FALSE(error_of([&] { make_store(c, *model); }, ErrorCode::kInvalidArgument).empty());
}

}  // namespace
}  // namespace clasp::server
