#include "index/wal.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/error.h"
#include "tests/index/temp_dir.h"
#include "tests/index/test_data.h"

namespace clasp::index {
namespace {

using testing::expect_item_eq;
using testing::make_items;
using testing::TempDir;
namespace fs = std::filesystem;

std::vector<char> read_bytes(const std::string& p) {
  std::vector<char> b(fs::file_size(p));
  std::ifstream(p, std::ios::binary).read(b.data(), b.size());
  return b;
}
void write_bytes(const std::string& p, const std::vector<char>& b) {
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(b.data(), b.size());
}

TEST(WriteAheadLog, RecordsRoundTrip) {
  TempDir dir;
  auto items = make_items(5, 12, 1);
  items[2].meta = {"lbl", "move the blue cube", "train/000002"};
  const std::string path = dir.file("x.wal");
  {
    auto log = WriteAheadLog::open(path, 4, nullptr, nullptr);
    for (const Item& it : items) log.append_add(it);
    log.append_remove(3);
    EXPECT_EQ(log.records(), 6u);
  }
  std::vector<WriteAheadLog::Record> recs;
  uint64_t base = 0;
  auto log = WriteAheadLog::open(path, 0, &recs, &base);
  EXPECT_EQ(base, 4u);
  ASSERT_EQ(recs.size(), 6u);
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(recs[i].type, WriteAheadLog::Record::Type::kAdd);
    expect_item_eq(recs[i].item, items[i]);
  }
  EXPECT_EQ(recs[5].type, WriteAheadLog::Record::Type::kRemove);
  EXPECT_EQ(recs[5].item.id, 3u);
}

TEST(WriteAheadLog, TornTailIsDroppedEverythingBeforeKept) {
  TempDir dir;
  const auto items = make_items(4, 8, 2);
  const std::string path = dir.file("t.wal");
  { auto log = WriteAheadLog::open(path, 0, nullptr, nullptr); for (const Item& it : items) log.append_add(it); }
  const auto full = read_bytes(path);
  const size_t rec = (full.size() - 32) / 4;  // equal-size records
  // Cut anywhere inside the last record (including inside its 8-byte record header).
  for (size_t cut : {size_t(1), size_t(5), size_t(9), rec - 1}) {
    std::vector<char> t(full.begin(), full.end() - cut);
    write_bytes(path, t);
    std::vector<WriteAheadLog::Record> recs;
    auto log = WriteAheadLog::open(path, 0, &recs, nullptr);
    ASSERT_EQ(recs.size(), 3u) << "cut " << cut;
    expect_item_eq(recs[2].item, items[2]);
    EXPECT_EQ(log.dropped_tail_bytes(), rec - cut);
    // The torn bytes are gone from the file, so a new append lands right after record 3.
    log.append_add(items[3]);
    std::vector<WriteAheadLog::Record> again;
    WriteAheadLog::open(path, 0, &again, nullptr);
    ASSERT_EQ(again.size(), 4u);
    expect_item_eq(again[3].item, items[3]);
  }
  // Garbage appended after the last good record (a torn write of a next record) is dropped too.
  auto g = full;
  for (int i = 0; i < 13; ++i) g.push_back(char(0x7F));
  write_bytes(path, g);
  std::vector<WriteAheadLog::Record> recs;
  WriteAheadLog::open(path, 0, &recs, nullptr);
  EXPECT_EQ(recs.size(), 4u);
}

TEST(WriteAheadLog, CorruptionBeforeTheTailIsRefused) {
  TempDir dir;
  const std::string path = dir.file("c.wal");
  { auto log = WriteAheadLog::open(path, 0, nullptr, nullptr); for (const Item& it : make_items(4, 8, 2)) log.append_add(it); }
  const auto full = read_bytes(path);
  auto c = full;
  c[32 + 20] ^= 1;  // inside record 1's payload
  write_bytes(path, c);
  try {
    WriteAheadLog::open(path, 0, nullptr, nullptr);
    ADD_FAILURE() << "corrupt log opened";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCorrupt);
    EXPECT_NE(std::string(e.what()).find("refusing"), std::string::npos) << e.what();
  }
  auto h = full;
  h[17] ^= 1;  // header base generation
  write_bytes(path, h);
  EXPECT_THROW(WriteAheadLog::open(path, 0, nullptr, nullptr), Error);
  write_bytes(path, std::vector<char>(full.begin(), full.begin() + 20));  // truncated header
  EXPECT_THROW(WriteAheadLog::open(path, 0, nullptr, nullptr), Error);
}

}  // namespace
}  // namespace clasp::index
