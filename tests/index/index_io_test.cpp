#include "index/index_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/error.h"
#include "common/binary_io.h"
#include "index/factory.h"
#include "index/flat_index.h"
#include "tests/index/temp_dir.h"
#include "tests/index/test_data.h"

namespace clasp::index {
namespace {

using testing::make_items;
using testing::TempDir;

void expect_same_index(const Index& a, const Index& b, const std::vector<Item>& queries) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.dim(), b.dim());
  EXPECT_EQ(a.description(), b.description());
  EXPECT_EQ(a.ids(), b.ids());
  for (uint64_t id : a.ids()) {
    const auto x = a.get(id), y = b.get(id);
    ASSERT_TRUE(x && y);
    EXPECT_EQ(x->mean, y->mean);
    EXPECT_EQ(x->sigma, y->sigma);
    EXPECT_EQ(x->meta, y->meta);
    EXPECT_EQ(x->modality, y->modality);
  }
  for (Score s : {Score::kInnerProduct, Score::kWasserstein2}) {
    SearchParams p;
    p.score = s;
    for (const Item& q : queries) EXPECT_EQ(a.search_one(q.view(), 10, p), b.search_one(q.view(), 10, p));
  }
}

class IndexIo : public ::testing::TestWithParam<const char*> {};

TEST_P(IndexIo, SaveLoadRoundTripMappedAndCopied) {
  TempDir dir;
  const auto items = make_items(600, 40, 21, 8);
  const auto queries = make_items(5, 40, 22, 8, 10000);
  auto index = make_index(GetParam(), 40);
  index->add_batch(items);
  for (uint64_t id : {3, 77, 599}) EXPECT_TRUE(index->remove(id));
  Item extra = items[3];
  extra.id = 5000;
  extra.meta.text = "push the red block to the left";
  index->add(extra);
  const std::string path = dir.file("a.snap");
  save_index(*index, path, 7);
  for (bool map : {true, false}) {
    uint64_t gen = 0;
    auto loaded = load_index(path, {map}, &gen);
    EXPECT_EQ(gen, 7u);
    expect_same_index(*index, *loaded, queries);
    // A mapped index copies its rows on the first write and keeps working.
    Item more = items[10];
    more.id = 6000;
    loaded->add(more);
    EXPECT_TRUE(loaded->remove(11));
    EXPECT_EQ(loaded->size(), index->size());
    const auto top = loaded->search_one(more.view(), 2);  // the copy and its original tie
    ASSERT_EQ(top.size(), 2u);
    EXPECT_TRUE((top[0].id == 10 && top[1].id == 6000) || (top[0].id == 6000 && top[1].id == 10));
  }
  const auto info = inspect_index(path);
  EXPECT_EQ(info.items, index->size() + (std::string(GetParam()).rfind("Flat", 0) == 0 ? 0 : 3));  // HNSW keeps tombstones
  EXPECT_EQ(info.dim, 40u);
  EXPECT_EQ(info.generation, 7u);
}

TEST_P(IndexIo, RefusesTruncatedAndCorruptSnapshots) {
  TempDir dir;
  auto index = make_index(GetParam(), 16);
  index->add_batch(make_items(50, 16, 3, 4));
  const std::string path = dir.file("b.snap");
  save_index(*index, path);
  const auto size = std::filesystem::file_size(path);
  std::vector<char> bytes(size);
  std::ifstream(path, std::ios::binary).read(bytes.data(), size);
  auto write = [&](const std::vector<char>& b, const std::string& p) {
    std::ofstream(p, std::ios::binary).write(b.data(), b.size());
  };
  auto expect_code = [&](const std::string& p, ErrorCode code) {
    try {
      load_index(p);
      ADD_FAILURE() << p << " loaded";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), code) << e.what();
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << "message must name the file: " << e.what();
    }
  };
  for (size_t cut : {size_t(0), size_t(10), size_t(32), size / 2, size - 1}) {
    std::vector<char> t(bytes.begin(), bytes.begin() + cut);
    write(t, dir.file("t.snap"));
    expect_code(dir.file("t.snap"), ErrorCode::kCorrupt);
  }
  for (size_t at : {size_t(3), size_t(20), size_t(40), size / 2, size - 2}) {
    auto c = bytes;
    c[at] ^= 0x5A;
    write(c, dir.file("c.snap"));
    expect_code(dir.file("c.snap"), ErrorCode::kCorrupt);
  }
  expect_code(dir.file("missing.snap"), ErrorCode::kNotFound);
}

INSTANTIATE_TEST_SUITE_P(Types, IndexIo, ::testing::Values("Flat", "Flat,fp16", "Flat,int8", "HNSW8,ef=32,efC=40"));

// Snapshot v1 (before row storage was recorded: fp32 rows, no storage field) still loads.
TEST(IndexIoVersions, ReadsVersion1Snapshots) {
  TempDir dir;
  const size_t d = 20, dp = 32;
  const auto items = make_items(30, d, 4);
  FlatIndex index(d);
  index.add_batch(items);
  BinaryWriter w;
  w.put_string("Flat");
  w.put<uint64_t>(3);
  w.put<uint64_t>(d);
  w.put<uint64_t>(items.size());
  std::vector<float> means(items.size() * dp, 0.0f), sigmas(means.size(), 0.0f), bias, inv;
  std::vector<uint64_t> ids;
  std::vector<uint8_t> mods;
  for (size_t i = 0; i < items.size(); ++i) {
    std::copy(items[i].mean.begin(), items[i].mean.end(), means.begin() + i * dp);
    std::copy(items[i].sigma.begin(), items[i].sigma.end(), sigmas.begin() + i * dp);
    bias.push_back(index.store().biases()[i]);
    inv.push_back(index.store().inv_norms()[i]);
    ids.push_back(items[i].id);
    mods.push_back(static_cast<uint8_t>(items[i].modality));
  }
  w.put_vector(means);
  w.put_vector(sigmas);
  w.put_vector(bias);
  w.put_vector(inv);
  w.put_vector(ids);
  w.put_vector(mods);
  for (const Item& it : items) w.put_string(it.meta.label), w.put_string(it.meta.text), w.put_string(it.meta.episode);
  const std::string path = dir.file("v1.snap");
  w.commit(path, "CLASPIDX", 1);
  uint64_t gen = 0;
  const auto loaded = load_index(path, {}, &gen);
  EXPECT_EQ(gen, 3u);
  expect_same_index(index, *loaded, make_items(4, d, 5, 0, 100));
  EXPECT_EQ(inspect_index(path).items, items.size());
}

// A snapshot whose description and recorded row storage disagree is refused, not reinterpreted.
TEST(IndexIoVersions, RefusesStorageThatContradictsTheDescription) {
  TempDir dir;
  FlatIndex index(16);
  index.add_batch(make_items(10, 16, 4));
  BinaryWriter w;
  w.put_string("Flat,int8");
  w.put<uint64_t>(0);
  index.store().save(w);  // fp32 rows
  const std::string path = dir.file("lie.snap");
  w.commit(path, "CLASPIDX", 2);
  try {
    load_index(path);
    ADD_FAILURE() << "loaded";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCorrupt) << e.what();
    EXPECT_NE(std::string(e.what()).find("int8"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace clasp::index
