// index/index: modality names, item / batch / query validation, and the base class's defaults
// (add_batch validates everything first, remove is unsupported, search_one forwards).
#include "index/index.h"

#include <limits>
#include <map>

#include <gtest/gtest.h>

#include "common/error.h"

namespace clasp::index {
namespace {

Item item(uint64_t id, std::vector<float> mean, std::vector<float> sigma = {}) {
  Item it;
  it.id = id;
  it.mean = std::move(mean);
  it.sigma = std::move(sigma);
  return it;
}

// A minimal index: an id -> item map whose search returns the items in id order with score = id.
class MapIndex : public Index {
 public:
  size_t dim() const override { return 2; }
  size_t size() const override { return items_.size(); }
  std::string description() const override { return "Map"; }
  void add(const Item& it) override {
    validate(it);
    items_[it.id] = it;
  }
  std::optional<Item> get(uint64_t id) const override {
    auto f = items_.find(id);
    return f == items_.end() ? std::nullopt : std::optional<Item>(f->second);
  }
  std::vector<uint64_t> ids() const override {
    std::vector<uint64_t> out;
    for (const auto& [id, it] : items_) out.push_back(id);
    return out;
  }
  std::vector<std::vector<Hit>> search(std::span<const GaussianView> queries, size_t k,
                                       const SearchParams&) const override {
    std::vector<std::vector<Hit>> out(queries.size());
    for (auto& hits : out)
      for (const auto& [id, it] : items_)
        if (hits.size() < k) hits.push_back({id, static_cast<float>(id)});
    return out;
  }

 private:
  std::map<uint64_t, Item> items_;
};

TEST(Index, ModalityNames) {
  EXPECT_STREQ(modality_name(Modality::kText), "text");
  EXPECT_STREQ(modality_name(Modality::kBehaviour), "behaviour");
  EXPECT_EQ(parse_modality("text"), Modality::kText);
  EXPECT_EQ(parse_modality("behaviour"), Modality::kBehaviour);
  EXPECT_EQ(parse_modality("behavior"), Modality::kBehaviour);
  EXPECT_THROW(parse_modality("image"), Error);
  EXPECT_THROW(parse_modality("Text"), Error);
}

TEST(Index, CheckItemNamesTheItem) {
  EXPECT_NO_THROW(check_item(item(1, {0.5f, 1}), 2));
  EXPECT_NO_THROW(check_item(item(1, {0.5f, 1}, {0.1f, 0.2f}), 2));
  try {
    check_item(item(42, {0.5f, std::numeric_limits<float>::quiet_NaN()}), 2);
    FAIL() << "NaN accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("item 42: mean[1] is not finite", 0), 0u) << e.what();
  }
  EXPECT_THROW(check_item(item(1, {0.5f}), 2), Error);
  EXPECT_THROW(check_item(item(1, {0.5f, 1}, {0.1f}), 2), Error);
  Item bad = item(3, {1, 2});
  bad.modality = static_cast<Modality>(5);
  EXPECT_THROW(check_item(bad, 2), Error);
}

TEST(Index, CheckBatchIdsRefusesRepeatsReservedAndPresentIds) {
  const std::vector<Item> ok{item(1, {1, 2}), item(2, {1, 2})};
  auto none = [](uint64_t) { return false; };
  EXPECT_NO_THROW(check_batch_ids(ok, none));
  EXPECT_THROW(check_batch_ids(std::vector<Item>{item(1, {1, 2}), item(1, {3, 4})}, none), Error);
  EXPECT_THROW(check_batch_ids(std::vector<Item>{item(~0ull, {1, 2})}, none), Error);
  EXPECT_THROW(check_batch_ids(ok, [](uint64_t id) { return id == 2; }), Error);
}

TEST(Index, CheckQueriesRefusesBadKAndParameters) {
  const std::vector<float> m{1, 2};
  const std::vector<GaussianView> q{{m, {}}};
  EXPECT_NO_THROW(check_queries(q, 2, 10, {}));
  EXPECT_THROW(check_queries(q, 2, 0, {}), Error);
  EXPECT_THROW(check_queries(q, 2, (1u << 20) + 1, {}), Error);
  EXPECT_THROW(check_queries(q, 3, 10, {}), Error);
  SearchParams p;
  p.threads = -1;
  EXPECT_THROW(check_queries(q, 2, 10, p), Error);
  p = {};
  p.mc.samples = 0;
  EXPECT_THROW(check_queries(q, 2, 10, p), Error);
  p.mc.samples = 65;
  EXPECT_THROW(check_queries(q, 2, 10, p), Error);
  p.mc.samples = 64;
  EXPECT_NO_THROW(check_queries(q, 2, 10, p));
}

TEST(Index, DefaultAddBatchIsAllOrNothingAndRemoveIsUnsupported) {
  MapIndex index;
  index.add(item(5, {1, 1}));
  // The third item is bad: nothing of the batch may be added.
  const std::vector<Item> bad{item(6, {1, 1}), item(7, {1, 1}), item(8, {1})};
  EXPECT_THROW(index.add_batch(bad), Error);
  EXPECT_EQ(index.size(), 1u);
  const std::vector<Item> dup{item(6, {1, 1}), item(5, {2, 2})};
  EXPECT_THROW(index.add_batch(dup), Error);
  EXPECT_EQ(index.size(), 1u);
  index.add_batch(std::vector<Item>{item(6, {1, 1}), item(7, {2, 2})});
  EXPECT_EQ(index.ids(), (std::vector<uint64_t>{5, 6, 7}));
  try {
    index.remove(5);
    FAIL() << "remove succeeded";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kUnsupported);
    EXPECT_STREQ(e.what(), "Map: remove is not supported");
  }
  const std::vector<float> m{0, 0};
  const auto hits = index.search_one({m, {}}, 2);
  EXPECT_EQ(hits, (std::vector<Hit>{{5, 5.0f}, {6, 6.0f}}));
}

}  // namespace
}  // namespace clasp::index
