// index/vector_store: padded rows, per-row constants, swap-remove and tombstones, and the snapshot
// section round trip (owned and memory-mapped) with corrupt fields refused.
#include "index/vector_store.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"
#include "tests/index/temp_dir.h"
#include "tests/index/test_data.h"

namespace clasp::index {
namespace {

using testing::expect_item_eq;
constexpr std::string_view kMagic = "VSTEST01";

Item simple(uint64_t id, std::vector<float> mean, std::vector<float> sigma, std::string label = "") {
  Item it;
  it.id = id;
  it.modality = id % 2 ? Modality::kText : Modality::kBehaviour;
  it.mean = std::move(mean);
  it.sigma = std::move(sigma);
  it.meta = {label, "text " + std::to_string(id), "train/" + std::to_string(id)};
  return it;
}

TEST(VectorStore, RowsArePaddedAndConstantsPrecomputed) {
  VectorStore s(3);
  EXPECT_EQ(s.padded_dim(), 16u);
  EXPECT_EQ(round_up16(16), 16u);
  EXPECT_EQ(round_up16(17), 32u);
  EXPECT_EQ(s.row_bytes(), 64u);
  EXPECT_EQ(s.bytes_per_item(), 2 * 64u + 17u);
  EXPECT_EQ(s.append(simple(10, {3, 0, 4}, {1, 2, 0}, "a")), 0u);
  EXPECT_EQ(s.append(simple(11, {0, 0, 0}, {}, "b")), 1u);
  EXPECT_FLOAT_EQ(s.biases()[0], -(25.0f + 5.0f));  // -(|mu|^2 + |sigma|^2)
  EXPECT_FLOAT_EQ(s.inv_norms()[0], 0.2f);
  EXPECT_EQ(s.inv_norms()[1], 0.0f);  // zero mean: no division by zero
  EXPECT_EQ(s.biases()[1], 0.0f);
  for (size_t j = 3; j < 16; ++j) EXPECT_EQ(s.mean(0)[j], 0.0f);
  EXPECT_EQ(s.sigma(1)[0], 0.0f);  // an empty sigma is stored as zeros
  EXPECT_EQ(s.item(1).sigma, (std::vector<float>{0, 0, 0}));
  expect_item_eq(s.item(0), simple(10, {3, 0, 4}, {1, 2, 0}, "a"));
  EXPECT_EQ(s.find(11), 1u);
  EXPECT_FALSE(s.find(12));
  EXPECT_EQ(s.modality(1), Modality::kText);
}

TEST(VectorStore, RefusesBadDimensionsAndIds) {
  EXPECT_THROW(VectorStore(0), Error);
  EXPECT_THROW(VectorStore((1u << 16) + 1), Error);
  VectorStore s(2);
  s.append(simple(1, {1, 2}, {}));
  EXPECT_THROW(s.append(simple(1, {3, 4}, {})), Error);
  EXPECT_THROW(s.append(simple(VectorStore::kDeadId, {3, 4}, {})), Error);
  EXPECT_EQ(s.size(), 1u);
}

TEST(VectorStore, SwapRemoveMovesTheLastRowAndMarkDeadKeepsRowNumbers) {
  VectorStore s(2, Storage::kI8);
  for (uint64_t id = 0; id < 4; ++id) s.append(simple(id, {float(id) + 1, -1}, {0.5f, 0.25f}));
  const Item last = s.item(3);
  s.swap_remove(1);
  EXPECT_EQ(s.size(), 3u);
  EXPECT_FALSE(s.find(1));
  EXPECT_EQ(s.find(3), 1u);
  expect_item_eq(s.item(1), last);
  EXPECT_FLOAT_EQ(s.biases()[1], -(16.0f + 1.0f + 0.25f + 0.0625f));
  s.swap_remove(2);  // the last row itself
  EXPECT_EQ(s.ids(), (std::vector<uint64_t>{0, 3}));
  s.mark_dead(0);
  EXPECT_TRUE(s.dead(0));
  EXPECT_EQ(s.size(), 2u);
  EXPECT_EQ(s.live(), 1u);
  EXPECT_FALSE(s.find(0));
  s.append(simple(0, {7, 7}, {}));  // a dead id may come back as a new row
  EXPECT_EQ(s.find(0), 2u);
}

TEST(VectorStore, SnapshotRoundTripsOwnedAndMappedInEveryStorage) {
  testing::TempDir dir;
  for (Storage st : {Storage::kF32, Storage::kF16, Storage::kI8}) {
    VectorStore s(20, st);
    auto items = testing::make_items(9, 20, 2);
    items[4].meta = {"L", "push the red block", "val/4"};
    for (const Item& it : items) s.append(it);
    s.mark_dead(6);
    const std::string path = dir.file(std::string("vs_") + storage_name(st));
    BinaryWriter w;
    s.save(w);
    w.commit(path, kMagic, 2);
    for (bool map : {false, true}) {
      auto r = BinaryReader::open(path, kMagic, 1, 2);
      VectorStore back = VectorStore::load(r, map);
      r.expect_end();
      ASSERT_EQ(back.size(), 9u);
      EXPECT_EQ(back.storage(), st);
      EXPECT_EQ(back.live(), 8u);
      EXPECT_TRUE(back.dead(6));
      for (size_t i = 0; i < 9; ++i) {
        if (i == 6) continue;
        expect_item_eq(back.item(i), s.item(i));
        EXPECT_EQ(back.biases()[i], s.biases()[i]);
        EXPECT_EQ(back.inv_norms()[i], s.inv_norms()[i]);
      }
      // A write to a mapped store copies its rows first; the loaded rows stay intact.
      back.append(simple(100, std::vector<float>(20, 0.5f), {}));
      expect_item_eq(back.item(4), s.item(4));
      EXPECT_EQ(back.find(100), 9u);
    }
  }
}

TEST(VectorStore, CorruptSnapshotFieldsAreRefused) {
  testing::TempDir dir;
  auto write = [&](auto&& body) {
    BinaryWriter w;
    body(w);
    w.commit(dir.file("bad"), kMagic, 2);
    return BinaryReader::open(dir.file("bad"), kMagic, 1, 2);
  };
  auto expect_corrupt = [](BinaryReader r) {
    try {
      VectorStore::load(r, false);
      ADD_FAILURE() << "loaded";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kCorrupt) << e.what();
    }
  };
  expect_corrupt(write([](BinaryWriter& w) { w.put<uint64_t>(0); }));  // dimension 0
  expect_corrupt(write([](BinaryWriter& w) { w.put<uint64_t>(4), w.put<uint32_t>(9); }));  // storage code
  // Two rows with the same id.
  VectorStore s(2);
  s.append(simple(1, {1, 2}, {}));
  s.append(simple(2, {1, 2}, {}));
  BinaryWriter w;
  s.save(w);
  auto bytes = w.payload();
  // ids follow the bias and inv_norm arrays; find the id 2 (u64 little-endian) and make it 1.
  bool patched = false;
  for (size_t i = 0; i + 16 <= bytes.size(); ++i)
    if (bytes[i] == 1 && std::all_of(&bytes[i + 1], &bytes[i + 8], [](uint8_t b) { return b == 0; }) &&
        bytes[i + 8] == 2 && std::all_of(&bytes[i + 9], &bytes[i + 16], [](uint8_t b) { return b == 0; })) {
      bytes[i + 8] = 1;
      patched = true;
      break;
    }
  ASSERT_TRUE(patched);
  expect_corrupt(write([&](BinaryWriter& w2) { w2.append(bytes.data(), bytes.size()); }));
  // Truncated: the reader refuses to read past the payload.
  expect_corrupt(write([&](BinaryWriter& w2) { w2.append(w.payload().data(), w.payload().size() - 5); }));
}

}  // namespace
}  // namespace clasp::index
