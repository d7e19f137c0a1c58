#include "common/binary_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace clasp {
namespace {

namespace fs = std::filesystem;

class BinaryIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("clasp_binary_io_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    path_ = (dir_ / "f.bin").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write_sample() {
    BinaryWriter w;
    w.put<uint32_t>(42);
    w.put_string("push the red moon");
    w.put_vector(std::vector<float>{1.f, 2.f, 3.5f});
    w.commit(path_, "CLASPTST", 3);
  }

  fs::path dir_;
  std::string path_;
};

TEST_F(BinaryIoTest, RoundTrip) {
  write_sample();
  auto r = BinaryReader::open(path_, "CLASPTST", 1, 3);
  EXPECT_EQ(r.version(), 3u);
  EXPECT_EQ(r.get<uint32_t>("n"), 42u);
  EXPECT_EQ(r.get_string("s"), "push the red moon");
  auto v = r.view_array<float>("v");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_FLOAT_EQ(v[2], 3.5f);
  r.expect_end();
  EXPECT_FALSE(fs::exists(dir_ / ".f.bin.tmp"));
}

TEST_F(BinaryIoTest, RefusesWrongMagicAndVersion) {
  write_sample();
  try {
    BinaryReader::open(path_, "CLASPXXX", 1, 3);
    FAIL() << "wrong magic accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCorrupt);
    EXPECT_NE(std::string(e.what()).find("bad magic"), std::string::npos);
  }
  try {
    BinaryReader::open(path_, "CLASPTST", 4, 5);
    FAIL() << "unsupported version accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kUnsupported);
  }
}

TEST_F(BinaryIoTest, RefusesEveryTruncation) {
  write_sample();
  const auto full = fs::file_size(path_);
  std::ifstream in(path_, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  for (size_t cut = 0; cut < full; ++cut) {
    std::ofstream(path_, std::ios::binary | std::ios::trunc).write(bytes.data(), cut);
    try {
      BinaryReader::open(path_, "CLASPTST", 1, 3);
      FAIL() << "truncated file of " << cut << " bytes accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kCorrupt) << e.what();
      EXPECT_NE(std::string(e.what()).find(path_), std::string::npos) << "error must name the file";
    }
  }
}

TEST_F(BinaryIoTest, RefusesEveryFlippedByte) {
  write_sample();
  std::ifstream in(path_, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ 0x01);
    std::ofstream(path_, std::ios::binary | std::ios::trunc).write(bad.data(), bad.size());
    EXPECT_THROW(BinaryReader::open(path_, "CLASPTST", 1, 3), Error) << "flip at byte " << i;
  }
}

TEST_F(BinaryIoTest, ReadsPastTheEndAreErrorsNotCrashes) {
  BinaryWriter w;
  w.put<uint64_t>(1000000);  // claims a huge array with no data behind it
  w.commit(path_, "CLASPTST", 1);
  auto r = BinaryReader::open(path_, "CLASPTST", 1, 1);
  EXPECT_THROW(r.get_vector<float>("claimed"), Error);
  auto r2 = BinaryReader::open(path_, "CLASPTST", 1, 1);
  r2.get<uint64_t>("x");
  EXPECT_THROW(r2.get<uint32_t>("beyond"), Error);
}

TEST_F(BinaryIoTest, MissingFileIsNotFound) {
  try {
    BinaryReader::open((dir_ / "nope.bin").string(), "CLASPTST", 1, 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNotFound);
  }
}

}  // namespace
}  // namespace clasp
