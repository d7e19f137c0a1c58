// common/json_config: a config section refuses unknown keys and wrongly typed values with an error
// naming the file kind, the section and the key; absent keys keep their defaults.
#include "common/json_config.h"

#include <string>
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

}  // namespace
}  // namespace clasp::json_config
