#include "index/wal.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/error.h"
#include "index/durable_index.h"
#include "index/factory.h"
#include "tests/index/temp_dir.h"
#include "tests/index/test_data.h"

namespace clasp::index {
namespace {

using testing::make_items;
using testing::TempDir;
namespace fs = std::filesystem;

void expect_item_eq(const Item& a, const Item& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.modality, b.modality);
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.sigma, b.sigma);
  EXPECT_EQ(a.meta, b.meta);
}

// The item as an index of this description stores it (fp16 / int8 rows return decoded values;
// encoding is deterministic, so a replayed add must give exactly this).
Item as_stored(const Item& it, const std::string& description) {
  auto index = make_index(description, it.mean.size());
  index->add(it);
  return *index->get(it.id);
}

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

class Durable : public ::testing::TestWithParam<const char*> {};

TEST_P(Durable, ReplayCheckpointAndStaleLog) {
  TempDir dir;
  const auto items = make_items(40, 16, 9, 4);
  {
    auto d = DurableIndex::open(dir.path.string(), GetParam(), 16);
    for (size_t i = 0; i < 20; ++i) d->add(items[i]);
    EXPECT_TRUE(d->remove(5));
    EXPECT_FALSE(d->remove(5));
    EXPECT_THROW(d->add(items[0]), Error);  // duplicate: refused, not logged
    EXPECT_EQ(d->log_records(), 21u);
  }
  {
    auto d = DurableIndex::open(dir.path.string(), GetParam(), 16);
    EXPECT_EQ(d->replayed_records(), 21u);
    EXPECT_EQ(d->index().size(), 19u);
    EXPECT_FALSE(d->index().get(5));
    expect_item_eq(*d->index().get(7), as_stored(items[7], GetParam()));
    d->checkpoint();
    EXPECT_EQ(d->generation(), 1u);
    EXPECT_EQ(d->log_records(), 0u);
    for (size_t i = 20; i < 30; ++i) d->add(items[i]);
  }
  // Simulate a crash between a checkpoint's snapshot and its log reset: an old log (base 1)
  // beside a newer snapshot (generation 2) must be discarded, not replayed twice.
  const std::string old_log = dir.file("old.wal");
  fs::copy_file(dir.file("index.wal"), old_log);
  {
    auto d = DurableIndex::open(dir.path.string(), GetParam(), 16);
    EXPECT_EQ(d->index().size(), 29u);
    d->checkpoint();
  }
  fs::copy_file(old_log, dir.file("index.wal"), fs::copy_options::overwrite_existing);
  {
    auto d = DurableIndex::open(dir.path.string(), GetParam(), 16);
    EXPECT_EQ(d->generation(), 2u);
    EXPECT_EQ(d->replayed_records(), 0u);
    EXPECT_EQ(d->index().size(), 29u);
  }
  EXPECT_THROW(DurableIndex::open(dir.path.string(), GetParam(), 17), Error);  // wrong dimension
}

TEST_P(Durable, BatchAddIsOneValidatedLoggedStep) {
  TempDir dir;
  const auto items = make_items(30, 16, 19, 4);
  {
    auto d = DurableIndex::open(dir.path.string(), GetParam(), 16);
    d->add_batch(std::span(items.data(), 20));
    EXPECT_EQ(d->log_records(), 20u);
    std::vector<Item> bad(items.begin() + 20, items.end());
    bad.push_back(items[21]);  // repeats within the batch
    EXPECT_THROW(d->add_batch(bad), Error);
    bad.pop_back();
    bad.push_back(items[0]);  // already present
    EXPECT_THROW(d->add_batch(bad), Error);
    EXPECT_EQ(d->log_records(), 20u);  // nothing logged by the refused batches
    EXPECT_EQ(d->index().size(), 20u);
  }
  auto d = DurableIndex::open(dir.path.string(), GetParam(), 16);
  EXPECT_EQ(d->index().size(), 20u);
  for (size_t i = 0; i < 20; ++i) expect_item_eq(*d->index().get(i), as_stored(items[i], GetParam()));
}

// Crash safety: a child process adds items through a DurableIndex and reports each acknowledged
// id on a pipe; the parent SIGKILLs it mid-stream, reopens, and every acknowledged add must be
// there, intact, with nothing else but possibly the one add in flight.
TEST_P(Durable, KilledWriterLosesNothingAcknowledged) {
  TempDir dir;
  const size_t d = 32, n = 20000;  // the child blocks once the pipe holds ~8k unread acks: never finishes
  const auto items = make_items(n, d, 77, 8);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    try {
      auto di = DurableIndex::open(dir.path.string(), GetParam(), d);
      for (size_t i = 0; i < n; ++i) {
        di->add(items[i]);
        if (i == 300) di->checkpoint();  // the kill may land before or after a checkpoint
        const uint64_t id = items[i].id;
        if (::write(fds[1], &id, sizeof id) != sizeof id) ::_exit(3);
      }
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  std::vector<uint64_t> acked;
  uint64_t id;
  while (acked.size() < 600 && ::read(fds[0], &id, sizeof id) == sizeof id) acked.push_back(id);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  while (::read(fds[0], &id, sizeof id) == sizeof id) acked.push_back(id);  // acks already in the pipe
  ::close(fds[0]);
  ASSERT_TRUE(WIFSIGNALED(status)) << "writer finished before the kill; make n larger";
  ASSERT_GE(acked.size(), 600u);

  auto di = DurableIndex::open(dir.path.string(), GetParam(), d);
  const Index& index = di->index();
  EXPECT_GE(index.size(), acked.size());
  EXPECT_LE(index.size(), acked.size() + 1);  // at most the add that was in flight
  for (uint64_t a : acked) {
    const auto got = index.get(a);
    ASSERT_TRUE(got) << "acknowledged id " << a << " lost";
  }
  for (uint64_t live : index.ids()) {  // no garbage: every stored item is exactly what was added
    ASSERT_LT(live, n);
    expect_item_eq(*index.get(live), as_stored(items[live], GetParam()));
  }
}

// A refused add is refused before it is logged: the log never holds a record that cannot replay.
TEST(DurableIndexValidation, StorageRangeIsCheckedBeforeLogging) {
  TempDir dir;
  auto items = make_items(3, 16, 9);
  items[1].sigma[0] = 70000.0f;  // outside fp16
  {
    auto d = DurableIndex::open(dir.path.string(), "Flat,fp16", 16);
    d->add(items[0]);
    EXPECT_THROW(d->add(items[1]), Error);
    EXPECT_THROW(d->add_batch(std::vector<Item>{items[2], items[1]}), Error);
    EXPECT_EQ(d->log_records(), 1u);
  }
  auto d = DurableIndex::open(dir.path.string(), "Flat,fp16", 16);  // replays cleanly
  EXPECT_EQ(d->index().size(), 1u);
}

INSTANTIATE_TEST_SUITE_P(Types, Durable, ::testing::Values("Flat", "Flat,int8", "HNSW8,ef=32,efC=40"));

}  // namespace
}  // namespace clasp::index
