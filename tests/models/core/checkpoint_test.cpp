#include "models/core/checkpoint.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace clasp::models {
namespace {

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "clasp_models_checkpoint_test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TEST(Checkpoint, RoundTripsParamsMomentsAndMeta) {
  Rng rng(1);
  Parameter<float> a("enc.a", 3, 4), b("enc.b", 1, 4);
  a.init_normal(rng, 1.0);
  b.init_normal(rng, 1.0);
  a.m = MatF::Constant(3, 4, 0.5f);
  a.v = MatF::Constant(3, 4, 0.25f);
  Checkpoint c;
  c.meta_json = R"({"variant":"distributional"})";
  c.add_params({&a, &b}, true);
  const std::string path = temp_path("round.model");
  c.save(path);

  const Checkpoint r = Checkpoint::load(path);
  EXPECT_EQ(r.meta_json, c.meta_json);
  Parameter<float> a2("enc.a", 3, 4), b2("enc.b", 1, 4);
  r.load_params({&a2, &b2}, true);
  EXPECT_EQ(a2.value, a.value);
  EXPECT_EQ(b2.value, b.value);
  EXPECT_EQ(a2.m, a.m);
  EXPECT_EQ(a2.v, a.v);
  EXPECT_EQ(b2.m.size(), 0);  // b had no moments

  Parameter<float> wrong("enc.a", 4, 3);
  EXPECT_THROW(r.load_params({&wrong}, false), Error);
  Parameter<float> missing("enc.c", 1, 1);
  EXPECT_THROW(r.load_params({&missing}, false), Error);
}

TEST(Checkpoint, RejectsTruncatedCorruptAndForeignFiles) {
  Checkpoint c;
  c.meta_json = "{}";
  c.add("t", MatF::Ones(16, 16));
  const std::string path = temp_path("victim.model");
  c.save(path);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& name, const std::string& data) {
    const std::string p = temp_path(name);
    std::ofstream(p, std::ios::binary) << data;
    return p;
  };
  EXPECT_THROW(Checkpoint::load(write("trunc.model", bytes.substr(0, bytes.size() - 7))), Error);
  EXPECT_THROW(Checkpoint::load(write("header.model", bytes.substr(0, 10))), Error);
  std::string flipped = bytes;
  flipped[flipped.size() - 5] ^= 0x40;
  EXPECT_THROW(Checkpoint::load(write("flip.model", flipped)), Error);
  std::string foreign = bytes;
  foreign[0] = 'X';
  EXPECT_THROW(Checkpoint::load(write("magic.model", foreign)), Error);
  try {
    Checkpoint::load(temp_path("does-not-exist.model"));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNotFound);
  }
}

}  // namespace
}  // namespace clasp::models
