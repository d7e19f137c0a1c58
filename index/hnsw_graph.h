// The HNSW graph (Malkov & Yashunin): layered proximity graphs over node numbers, with no vector
// storage and no IO of its own. Distances come from caller functors returning a similarity
// (higher is closer):
//   QuerySim: float(uint32_t node)                 similarity of the current query to `node`
//   PairSim:  float(uint32_t a, uint32_t b)        similarity between two stored nodes (build)
//   Touch:    void(uint32_t node)                  prefetch what the similarity of `node` reads
// A hop reads up to 2M neighbours' vectors at random places: at 1M items they are in DRAM, so the
// searches first drop the visited neighbours and call Touch on the rest, then score them, so the
// loads overlap instead of costing one dependent miss each.
// Parallel build: insert() may run concurrently for different nodes once reserve() sized the
// graph; a node's links are guarded by one of kLockStripes mutexes (node % stripes: a lock is never
// held while taking another, so sharing cannot deadlock, and the 2.6 MB table stays in cache where
// one mutex per node would add a 40 MB array read at random) and the entry point by a global one.
// The link array and visited marks are huge-page advised (aligned_buffer.h): the build reads them
// at random, and at 1M nodes their 4 KiB pages alone would miss the TLB on most reads.
// search() must not run concurrently with insert() (the owning index's shared_mutex ensures it).
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <queue>
#include <utility>
#include <vector>

#include "common/binary_io.h"
#include "common/error.h"
#include "common/rng.h"
#include "index/aligned_buffer.h"

namespace clasp::index {

class HnswGraph {
 public:
  struct Params {
    int M = 32;                 // links per node on upper levels; 2*M on level 0
    int ef_construction = 200;  // candidate list size while inserting
    uint64_t seed = 42;         // level draws are Rng::stream(seed, node): reproducible levels
  };
  using Cand = std::pair<float, uint32_t>;  // (similarity, node)
  struct NoTouch {
    void operator()(uint32_t) const {}
  };

  explicit HnswGraph(Params p) : p_(p), m0_(2 * p.M), ml_(1.0 / std::log(double(std::max(2, p.M)))) {
    CLASP_CHECK(p.M >= 2 && p.M <= 256, "HNSW: M must be in 2..256, got ", p.M);
    CLASP_CHECK(p.ef_construction >= 1, "HNSW: efConstruction must be >= 1");
  }
  const Params& params() const { return p_; }
  size_t size() const { return levels_.size(); }

  /// Makes room for nodes [0, n); must not run concurrently with insert().
  void reserve(size_t n) {
    if (n <= levels_.size()) return;
    if (n > capacity_) {  // geometric growth: single adds stay amortised O(1)
      capacity_ = std::max(n, capacity_ * 2);
      links0_.resize(capacity_ * (m0_ + 1), 0);
      upper_.resize(capacity_);
    }
    const size_t old = levels_.size();
    levels_.resize(n, -1);
    for (size_t i = old; i < n; ++i) levels_[i] = draw_level(i);
  }

  /// Links node (already reserved) into the graph.
  template <typename PairSim, typename Touch = NoTouch>
  void insert(uint32_t node, PairSim&& sim, Touch&& touch = {}) {
    const int level = levels_[node];
    std::unique_lock<std::mutex> top(*entry_mu_);
    if (entry_ < 0) {  // the first node becomes the entry point
      upper_[node].assign(size_t(level) * (p_.M + 1), 0);
      entry_ = node;
      max_level_ = level;
      return;
    }
    {
      std::lock_guard<std::mutex> l(lock_of(node));
      upper_[node].assign(size_t(level) * (p_.M + 1), 0);
    }
    const int max_level = max_level_;
    uint32_t ep = static_cast<uint32_t>(entry_);
    if (level <= max_level) top.unlock();  // only a new top level keeps the global lock
    auto q = [&](uint32_t x) { return sim(node, x); };
    float ep_sim = q(ep);
    for (int l = max_level; l > level; --l) greedy(q, l, ep, ep_sim, true, touch);
    std::vector<Cand> eps{{ep_sim, ep}};
    for (int l = std::min(level, max_level); l >= 0; --l) {
      auto cands = search_layer<true>(q, eps, p_.ef_construction, l, touch);
      const size_t mmax = l == 0 ? m0_ : p_.M;
      auto chosen = select(cands, p_.M, sim);
      {
        std::lock_guard<std::mutex> g(lock_of(node));
        set_links(node, l, chosen);
      }
      for (const Cand& c : chosen) connect(c.second, node, c.first, l, mmax, sim);
      eps = std::move(cands);
    }
    if (level > max_level) {
      entry_ = node;
      max_level_ = level;
    }
  }

  /// Best `ef` candidates for the query, best first (greedy descent, then a beam at level 0).
  template <typename QuerySim, typename Touch = NoTouch>
  std::vector<Cand> search(QuerySim&& q, size_t ef, Touch&& touch = {}) const {
    if (entry_ < 0) return {};
    uint32_t ep = static_cast<uint32_t>(entry_);
    float ep_sim = q(ep);
    for (int l = max_level_; l > 0; --l) greedy(q, l, ep, ep_sim, false, touch);
    auto res = search_layer<false>(q, {{ep_sim, ep}}, ef, 0, touch);
    std::sort(res.begin(), res.end(), [](const Cand& a, const Cand& b) { return a.first > b.first; });
    return res;
  }

  /// Links of node on level l.
  std::pair<const uint32_t*, uint32_t> links(uint32_t node, int l) const {
    const uint32_t* p = l == 0 ? &links0_[size_t(node) * (m0_ + 1)] : &upper_[node][size_t(l - 1) * (p_.M + 1)];
    return {p + 1, p[0]};
  }
  int level(uint32_t node) const { return levels_[node]; }

  /// Bytes of graph structure per node (level-0 links plus the average upper-level share).
  double bytes_per_node() const {
    size_t up = 0;
    for (size_t i = 0; i < levels_.size(); ++i) up += upper_[i].size() * 4;
    return double(m0_ + 1) * 4 + 4 + (levels_.empty() ? 0.0 : double(up) / levels_.size());
  }

  void save(BinaryWriter& w) const {
    w.put<int32_t>(p_.M);
    w.put<int32_t>(p_.ef_construction);
    w.put<uint64_t>(p_.seed);
    w.put<int64_t>(entry_);
    w.put<int32_t>(max_level_);
    w.put_vector(levels_);
    w.put_array(std::span<const uint32_t>(links0_.data(), levels_.size() * (m0_ + 1)));
    for (size_t i = 0; i < levels_.size(); ++i) w.put_vector(upper_[i]);
  }
  /// Reads what save() wrote, checking every link against the node count.
  static HnswGraph load(BinaryReader& r, size_t nodes) {
    Params p;
    p.M = r.get<int32_t>("M");
    p.ef_construction = r.get<int32_t>("efConstruction");
    p.seed = r.get<uint64_t>("seed");
    CLASP_CHECK_CODE(p.M >= 2 && p.M <= 256 && p.ef_construction >= 1, ErrorCode::kCorrupt, r.path(),
                     ": bad HNSW parameters");
    HnswGraph g(p);
    g.entry_ = r.get<int64_t>("entry point");
    g.max_level_ = r.get<int32_t>("max level");
    g.levels_ = r.get_vector<int32_t>("levels", nodes);
    const auto links0 = r.get_vector<uint32_t>("level-0 links", nodes * (g.m0_ + 1));
    g.links0_.assign(links0.begin(), links0.end());
    CLASP_CHECK_CODE(g.levels_.size() == nodes && g.links0_.size() == nodes * (g.m0_ + 1) &&
                         g.entry_ >= -1 && g.entry_ < int64_t(nodes) && (nodes == 0) == (g.entry_ < 0),
                     ErrorCode::kCorrupt, r.path(), ": HNSW graph does not match ", nodes, " items");
    g.upper_.resize(nodes);
    g.capacity_ = nodes;
    for (size_t i = 0; i < nodes; ++i) {
      CLASP_CHECK_CODE(g.levels_[i] >= 0 && g.levels_[i] <= 64, ErrorCode::kCorrupt, r.path(), ": bad level");
      g.upper_[i] = r.get_vector<uint32_t>("upper links", size_t(g.levels_[i]) * (p.M + 1));
      CLASP_CHECK_CODE(g.upper_[i].size() == size_t(g.levels_[i]) * (p.M + 1), ErrorCode::kCorrupt, r.path(),
                       ": bad upper links of node ", i);
      for (int l = 0; l <= g.levels_[i]; ++l) {
        auto [lp, n] = g.links(uint32_t(i), l);
        CLASP_CHECK_CODE(n <= (l == 0 ? g.m0_ : size_t(p.M)), ErrorCode::kCorrupt, r.path(), ": bad link count");
        for (uint32_t j = 0; j < n; ++j)
          CLASP_CHECK_CODE(lp[j] < nodes, ErrorCode::kCorrupt, r.path(), ": link out of range at node ", i);
      }
    }
    if (g.entry_ >= 0)
      CLASP_CHECK_CODE(g.levels_[g.entry_] == g.max_level_, ErrorCode::kCorrupt, r.path(), ": bad entry point");
    return g;
  }

 private:
  int draw_level(size_t node) const {
    Rng rng = Rng::stream(p_.seed, node);
    const double u = 1.0 - rng.uniform();  // (0, 1]
    return std::min(32, static_cast<int>(-std::log(u) * ml_));
  }

  // Copies node's links on level l (under its lock while building).
  template <bool kLocked>
  void read_links(uint32_t node, int l, std::vector<uint32_t>& out) const {
    std::unique_lock<std::mutex> g;
    if constexpr (kLocked) g = std::unique_lock<std::mutex>(lock_of(node));
    auto [p, n] = links(node, l);
    out.assign(p, p + n);
  }

  template <typename QuerySim, typename Touch>
  void greedy(QuerySim& q, int l, uint32_t& ep, float& ep_sim, bool locked, Touch& touch) const {
    std::vector<uint32_t> nb;
    for (bool moved = true; moved;) {
      moved = false;
      if (locked) read_links<true>(ep, l, nb); else read_links<false>(ep, l, nb);
      for (uint32_t x : nb) touch(x);
      for (uint32_t x : nb) {
        const float s = q(x);
        if (s > ep_sim) ep_sim = s, ep = x, moved = true;
      }
    }
  }

  // Visited marks per thread: an epoch counter per node avoids clearing between searches.
  struct Visited {
    std::vector<uint32_t, AlignedAllocator<uint32_t>> mark;
    uint32_t epoch = 0;
    void start(size_t n) {
      if (mark.size() < n) mark.assign(n, 0), epoch = 0;
      if (++epoch == 0) std::fill(mark.begin(), mark.end(), 0), epoch = 1;
    }
    void prefetch(uint32_t x) const { __builtin_prefetch(&mark[x]); }
    bool test_set(uint32_t x) {
      if (mark[x] == epoch) return true;
      mark[x] = epoch;
      return false;
    }
  };

  template <bool kLocked, typename QuerySim, typename Touch>
  std::vector<Cand> search_layer(QuerySim& q, const std::vector<Cand>& eps, size_t ef, int l, Touch& touch) const {
    thread_local Visited vis;
    vis.start(levels_.size());
    auto worse = [](const Cand& a, const Cand& b) { return a.first > b.first; };   // min-heap
    auto better = [](const Cand& a, const Cand& b) { return a.first < b.first; };  // max-heap
    std::priority_queue<Cand, std::vector<Cand>, decltype(better)> cand(better);
    std::priority_queue<Cand, std::vector<Cand>, decltype(worse)> res(worse);
    for (const Cand& e : eps) {
      if (vis.test_set(e.second)) continue;
      cand.push(e);
      res.push(e);
      if (res.size() > ef) res.pop();
    }
    std::vector<uint32_t> nb;
    while (!cand.empty()) {
      const Cand c = cand.top();
      if (res.size() >= ef && c.first < res.top().first) break;
      cand.pop();
      read_links<kLocked>(c.second, l, nb);
      for (uint32_t x : nb) vis.prefetch(x);
      size_t fresh = 0;
      for (uint32_t x : nb)
        if (!vis.test_set(x)) nb[fresh++] = x, touch(x);
      for (size_t i = 0; i < fresh; ++i) {
        const uint32_t x = nb[i];
        const float s = q(x);
        if (res.size() < ef || s > res.top().first) {
          if (l == 0) __builtin_prefetch(&links0_[size_t(x) * (m0_ + 1)]);  // x may be expanded soon
          cand.push({s, x});
          res.push({s, x});
          if (res.size() > ef) res.pop();
        }
      }
    }
    std::vector<Cand> out;
    out.reserve(res.size());
    while (!res.empty()) out.push_back(res.top()), res.pop();
    std::reverse(out.begin(), out.end());  // best first
    return out;
  }

  // The HNSW neighbour heuristic: walk candidates best first and keep one only if it is closer to
  // the base than to every neighbour kept so far (spreads links over directions).
  template <typename PairSim>
  std::vector<Cand> select(std::vector<Cand> cands, size_t m, PairSim& sim) const {
    std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.first > b.first; });
    if (cands.size() <= m) return cands;
    std::vector<Cand> kept;
    for (const Cand& c : cands) {
      if (kept.size() >= m) break;
      bool ok = true;
      for (const Cand& k : kept)
        if (sim(c.second, k.second) > c.first) {
          ok = false;
          break;
        }
      if (ok) kept.push_back(c);
    }
    return kept;
  }

  std::mutex& lock_of(uint32_t node) const { return locks_[node & (kLockStripes - 1)]; }

  uint32_t* link_ptr(uint32_t node, int l) {
    return l == 0 ? &links0_[size_t(node) * (m0_ + 1)] : &upper_[node][size_t(l - 1) * (p_.M + 1)];
  }

  void set_links(uint32_t node, int l, const std::vector<Cand>& chosen) {
    uint32_t* p = link_ptr(node, l);
    p[0] = static_cast<uint32_t>(chosen.size());
    for (size_t i = 0; i < chosen.size(); ++i) p[1 + i] = chosen[i].second;
  }

  // Adds a back link n -> node, shrinking n's list with the heuristic when it overflows.
  template <typename PairSim>
  void connect(uint32_t n, uint32_t node, float s, int l, size_t mmax, PairSim& sim) {
    std::lock_guard<std::mutex> g(lock_of(n));
    uint32_t* p = link_ptr(n, l);
    for (uint32_t i = 0; i < p[0]; ++i)
      if (p[1 + i] == node) return;
    if (p[0] < mmax) {
      p[1 + p[0]] = node;
      ++p[0];
      return;
    }
    std::vector<Cand> c;
    c.reserve(p[0] + 1);
    c.push_back({s, node});
    for (uint32_t i = 0; i < p[0]; ++i) c.push_back({sim(n, p[1 + i]), p[1 + i]});
    const auto kept = select(std::move(c), mmax, sim);
    p[0] = static_cast<uint32_t>(kept.size());
    for (size_t i = 0; i < kept.size(); ++i) p[1 + i] = kept[i].second;
  }

  Params p_;
  size_t m0_;
  double ml_;
  std::vector<int32_t> levels_;
  static constexpr size_t kLockStripes = 1 << 16;
  std::vector<uint32_t, AlignedAllocator<uint32_t>> links0_;  // node * (2M + 1): count, then links
  std::vector<std::vector<uint32_t>> upper_;                  // per node: levels * (M + 1)
  std::unique_ptr<std::mutex[]> locks_ = std::make_unique<std::mutex[]>(kLockStripes);
  std::unique_ptr<std::mutex> entry_mu_ = std::make_unique<std::mutex>();  // movable graph
  size_t capacity_ = 0;
  int64_t entry_ = -1;
  int max_level_ = -1;
};

}  // namespace clasp::index
