#include "server/config.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/error.h"

namespace clasp::server {
namespace {

TEST(Config, ShippedConfigParses) {
  const std::string path = std::string(CLASP_SOURCE_DIR) + "/deploy/clasp.json";
  ASSERT_TRUE(std::filesystem::exists(path));
  const ServerConfig c = load_config(path);
  EXPECT_FALSE(c.server_id.empty());
  EXPECT_GE(c.dds.workers, 1u);
  // Relative paths resolve against deploy/.
  EXPECT_TRUE(c.dds.profile.empty() || std::filesystem::path(c.dds.profile).is_absolute());
  EXPECT_TRUE(c.dds.profile.empty() || std::filesystem::exists(c.dds.profile)) << c.dds.profile;
  // The shipped config names the shipped captioning heads, resolved against deploy/ like the model.
  EXPECT_TRUE(c.captioner.empty() || std::filesystem::exists(c.captioner)) << c.captioner;
}

TEST(Config, RoundTripsThroughJson) {
  ServerConfig c;
  c.server_id = "x";
  c.shard = 1;
  c.num_shards = 3;
  c.dds.workers = 5;
  c.limits.max_k = 77;
  const ServerConfig d = config_from_json(config_to_json(c));
  EXPECT_EQ(config_to_json(c), config_to_json(d));
  EXPECT_EQ(d.limits.max_k, 77u);
}

TEST(Config, RejectsUnknownKeysAndBadValues) {
  using nlohmann::json;
  EXPECT_THROW(config_from_json(json{{"workerz", 3}}), Error);
  EXPECT_THROW(config_from_json(json{{"dds", {{"queue", 3}}}}), Error);
  EXPECT_THROW(config_from_json(json{{"shard", 2}, {"num_shards", 2}}), Error);
  EXPECT_THROW(config_from_json(json{{"dds", {{"workers", 0}}}}), Error);
  EXPECT_THROW(config_from_json(json{{"dds", {{"domain", 231}}}}), Error);
  EXPECT_THROW(config_from_json(json{{"shard", "one"}}), Error);
  EXPECT_THROW(config_from_json(json{{"log_level", "loud"}}), Error);
  EXPECT_THROW(config_from_json(json::array()), Error);
  EXPECT_THROW(load_config("/nonexistent/clasp.json"), Error);
}

TEST(Config, RelativePathsFollowTheBaseDir) {
  const ServerConfig c = config_from_json(nlohmann::json{{"model", "m.model"}, {"index", {{"dir", "ix"}}}}, "/srv/clasp");
  EXPECT_EQ(c.model, "/srv/clasp/m.model");
  EXPECT_EQ(c.index_dir, "/srv/clasp/ix");
  EXPECT_EQ(c.captioner, "");  // none unless configured
  const ServerConfig h = config_from_json(nlohmann::json{{"model", "m.model"}, {"captioner", "m.aux"}}, "/srv/clasp");
  EXPECT_EQ(h.captioner, "/srv/clasp/m.aux");
  EXPECT_EQ(config_from_json(config_to_json(h)).captioner, h.captioner);
  EXPECT_THROW(config_from_json(nlohmann::json{{"captioner", 3}}), Error);
  const ServerConfig s = config_from_json(nlohmann::json{{"model", "/opt/clasp/m.model"}}, "/srv/clasp");
  EXPECT_EQ(s.model, "/opt/clasp/m.model");  // absolute paths are kept
}

}  // namespace
}  // namespace clasp::server
