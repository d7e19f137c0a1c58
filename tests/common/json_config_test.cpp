// common/json_config: a config section refuses unknown keys and wrongly typed values with an error
// naming the file kind, the section and the key; absent keys keep their defaults.
#include "common/json_config.h"

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

namespace clasp::json_config {
namespace {

using nlohmann::json;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    return e.what();
  }
  ADD_FAILURE() << "no clasp::Error thrown";
  return "";
}

TEST(JsonConfig, OnlyKeysAcceptsKnownKeysAndTheEmptyObject) {
  EXPECT_NO_THROW(only_keys(json::parse(R"({"lr": 0.1, "epochs": 3})"), "config", "train", {"lr", "epochs", "seed"}));
  EXPECT_NO_THROW(only_keys(json::object(), "config", "train", {}));
}

TEST(JsonConfig, OnlyKeysNamesTheUnknownKeyAndSection) {
  const auto msg = error_of([] { only_keys(json::parse(R"({"lr": 0.1, "epoch": 3})"), "aux config", "train", {"lr", "epochs"}); });
  EXPECT_EQ(msg, "aux config: unknown key 'epoch' in 'train'");
}

TEST(JsonConfig, OnlyKeysRefusesNonObjects) {
  for (const char* text : {"[1, 2]", "3", "\"train\"", "null"}) {
    const auto msg = error_of([&] { only_keys(json::parse(text), "config", "model", {"a"}); });
    EXPECT_EQ(msg, "config: 'model' must be a JSON object") << text;
  }
}

TEST(JsonConfig, ReadFillsPresentKeysAndKeepsDefaultsOfAbsentOnes) {
  const json j = json::parse(R"({"lr": 0.25, "name": "clasp", "layers": [4, 8], "shuffle": false})");
  double lr = 1.0;
  std::string name = "x";
  std::vector<int> layers;
  bool shuffle = true;
  int epochs = 7;
  read(j, "config", "lr", lr);
  read(j, "config", "name", name);
  read(j, "config", "layers", layers);
  read(j, "config", "shuffle", shuffle);
  read(j, "config", "epochs", epochs);
  EXPECT_EQ(lr, 0.25);
  EXPECT_EQ(name, "clasp");
  EXPECT_EQ(layers, (std::vector<int>{4, 8}));
  EXPECT_FALSE(shuffle);
  EXPECT_EQ(epochs, 7);
}

TEST(JsonConfig, ReadRefusesAWrongTypeNamingTheKey) {
  const json j = json::parse(R"({"epochs": "ten", "layers": [1, "two"]})");
  int epochs = 7;
  const auto msg = error_of([&] { read(j, "config", "epochs", epochs); });
  EXPECT_EQ(msg.rfind("config: bad value for 'epochs': ", 0), 0u) << msg;
  EXPECT_EQ(epochs, 7);  // untouched on failure
  std::vector<int> layers{9};
  const auto msg2 = error_of([&] { read(j, "results spec", "layers", layers); });
  EXPECT_NE(msg2.find("results spec: bad value for 'layers'"), std::string::npos) << msg2;
}

TEST(JsonConfig, LoadFileReadsAFileAndNamesItsKindAndPathOnFailure) {
  const auto dir = std::filesystem::temp_directory_path() / ("json_config_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string good = (dir / "good.json").string(), bad = (dir / "bad.json").string();
  std::ofstream(good) << R"({"lr": 0.5})";
  std::ofstream(bad) << R"({"lr": )";
  EXPECT_EQ(load_file(good, "config").at("lr").get<double>(), 0.5);
  try {
    load_file((dir / "missing.json").string(), "heads config");
    ADD_FAILURE() << "a missing file loaded";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNotFound);
    EXPECT_NE(std::string(e.what()).find("cannot open heads config '" + (dir / "missing.json").string() + "'"),
              std::string::npos) << e.what();
  }
  const std::string msg = error_of([&] { load_file(bad, "tables spec"); });
  EXPECT_NE(msg.find("tables spec '" + bad + "' is not valid JSON"), std::string::npos) << msg;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace clasp::json_config
