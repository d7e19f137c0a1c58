// index/durable_index: a snapshot plus a synced log. Replay, checkpoints, a stale log beside a newer
// snapshot, all-or-nothing batches, validation before logging, and a SIGKILLed writer.
#include "index/durable_index.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "common/error.h"
#include "index/factory.h"
#include "tests/index/temp_dir.h"
#include "tests/index/test_data.h"

namespace clasp::index {
namespace {

using testing::expect_item_eq;
using testing::make_items;
using testing::TempDir;
namespace fs = std::filesystem;

// The item as an index of this description stores it (fp16 / int8 rows return decoded values;
// encoding is deterministic, so a replayed add must give exactly this).
Item as_stored(const Item& it, const std::string& description) {
  auto index = make_index(description, it.mean.size());
  index->add(it);
  return *index->get(it.id);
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
