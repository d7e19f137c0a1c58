#include "models/eval/retrieval.h"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "models/train/episode_data.h"
#include "sim/split.h"

namespace clasp::models {

RetrievalScore parse_score(std::string_view name) {
  if (name == "ip") return RetrievalScore::kInnerProduct;
  if (name == "csd") return RetrievalScore::kCsd;
  if (name == "sample") return RetrievalScore::kSample;
  CLASP_CHECK(false, "unknown retrieval score '", name, "' (ip, csd, sample)");
  return RetrievalScore::kInnerProduct;
}

const char* score_name(RetrievalScore s) {
  switch (s) {
    case RetrievalScore::kInnerProduct: return "ip";
    case RetrievalScore::kCsd: return "csd";
    case RetrievalScore::kSample: return "sample";
  }
  return "?";
}

SplitEmbeddings embed_split(const ClaspModel& model, const sim::Dataset& data) {
  SplitEmbeddings out;
  for (const auto& e : data.episodes) {
    out.instructions.push_back(e.instruction);
    out.labels.push_back(e.label);
  }
  out.behaviour = encode_dataset_behaviours(model, data);
  out.text = model.encode_texts(out.instructions);
  return out;
}

namespace {
// Rows of a (N, D) matrix from embeddings: the means, or one sample each.
MatF stack(const std::vector<GaussianEmbedding>& g, bool sample, Rng& rng) {
  const Eigen::Index n = static_cast<Eigen::Index>(g.size());
  const Eigen::Index d = n ? static_cast<Eigen::Index>(g[0].mean.size()) : 0;
  MatF m(n, d);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index k = 0; k < d; ++k)
      m(i, k) = g[i].mean[k] + (sample ? static_cast<float>(rng.normal()) * g[i].sigma[k] : 0.0f);
  return m;
}

Eigen::VectorXf sigma_sq(const std::vector<GaussianEmbedding>& g) {
  Eigen::VectorXf s(static_cast<Eigen::Index>(g.size()));
  for (size_t i = 0; i < g.size(); ++i) {
    double a = 0;
    for (float v : g[i].sigma) a += double(v) * v;
    s(static_cast<Eigen::Index>(i)) = static_cast<float>(a);
  }
  return s;
}

// score(i, j): query i of side q against candidate j of side c, whole split.
MatF score_matrix(const MatF& q, const MatF& c, const Eigen::VectorXf& sq,
                  const Eigen::VectorXf& sc, RetrievalScore s) {
  MatF m(q.rows(), c.rows());
  m.noalias() = q * c.transpose();
  if (s == RetrievalScore::kCsd) {
    // -(||q||^2 - 2 q.c + ||c||^2 + sum sigma_q^2 + sum sigma_c^2)
    const Eigen::VectorXf qn = q.rowwise().squaredNorm(), cn = c.rowwise().squaredNorm();
    m *= 2.0f;
    m.colwise() -= qn + sq;
    m.rowwise() -= (cn + sc).transpose();
  }
  return m;
}

// The fields of a label the top-1 agreement compares; the target is everything after the
// pushed block (anchor block, location or direction, blocks to move away from).
bool same_target(const sim::SemanticLabel& a, const sim::SemanticLabel& b) {
  return a.target_block == b.target_block && a.location == b.location &&
         a.avoid_blocks == b.avoid_blocks;
}

enum Subgroup { kHeldOutLabel, kHeldOutPhrasing, kSeen, kNumSubgroups };
constexpr const char* kSubgroupNames[kNumSubgroups] = {"held_out_label", "held_out_phrasing",
                                                       "seen"};

// Per split item: what a query is compared by, computed once.
struct ItemInfo {
  std::string key;  // semantic equality (SemanticLabel::key is canonical)
  int subgroup = kSeen;
  int family = 0;
};

struct Counter {
  double strict[3] = {0, 0, 0}, semantic[3] = {0, 0, 0};
  double family = 0, block = 0, target = 0;  // top-1 agreements per label field
  double queries = 0;
  FieldAgreement fields() const {
    const double n = std::max(queries, 1.0);
    return {100.0 * family / n, 100.0 * block / n, 100.0 * target / n};
  }
  RecallAtK get(bool sem) const {
    const double* a = sem ? semantic : strict;
    const double n = std::max(queries, 1.0);
    return {100.0 * a[0] / n, 100.0 * a[1] / n, 100.0 * a[2] / n};
  }
};

// One direction's counts: overall, per subgroup, per family.
struct DirectionCounts {
  Counter all;
  Counter subgroup[kNumSubgroups];
  Counter family[sim::kNumTaskFamilies];
  std::map<std::string, int> r5_misses;  // label key -> strict misses at R@5
};

std::vector<std::pair<std::string, int>> sorted_misses(const std::map<std::string, int>& m) {
  std::vector<std::pair<std::string, int>> v(m.begin(), m.end());
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  return v;
}

// Ranks the gallery members for each query member and counts hits.
void count(const MatF& scores, const std::vector<int>& gallery,
           const std::vector<sim::SemanticLabel>& labels, const std::vector<ItemInfo>& info,
           DirectionCounts& d) {
  static constexpr int kKs[3] = {1, 5, 10};
  std::vector<int> order(gallery.size());
  for (int qi : gallery) {
    std::iota(order.begin(), order.end(), 0);
    const int top = std::min<int>(10, static_cast<int>(gallery.size()));
    std::partial_sort(order.begin(), order.begin() + top, order.end(), [&](int a, int b) {
      const float sa = scores(qi, gallery[a]), sb = scores(qi, gallery[b]);
      return sa != sb ? sa > sb : gallery[a] < gallery[b];
    });
    int strict_rank = 1 << 30, semantic_rank = 1 << 30;
    for (int r = 0; r < top; ++r) {
      const int j = gallery[order[r]];
      if (j == qi) strict_rank = std::min(strict_rank, r);
      if (info[j].key == info[qi].key) semantic_rank = std::min(semantic_rank, r);
    }
    if (strict_rank >= 5) ++d.r5_misses[info[qi].key];
    const sim::SemanticLabel &want = labels[qi], &got = labels[gallery[order[0]]];
    for (Counter* c : {&d.all, &d.subgroup[info[qi].subgroup], &d.family[info[qi].family]}) {
      c->family += got.family == want.family;
      c->block += got.block == want.block;
      c->target += same_target(got, want);
      for (int k = 0; k < 3; ++k) {
        c->strict[k] += strict_rank < kKs[k];
        c->semantic[k] += semantic_rank < kKs[k];
      }
      c->queries += 1;
    }
  }
}

GroupRecall group_recall(std::string name, int items, const Counter& t2b, const Counter& b2t) {
  GroupRecall g;
  g.name = std::move(name);
  g.items = items;
  g.text_to_behaviour_strict = t2b.get(false).r1;
  g.text_to_behaviour_semantic = t2b.get(true).r1;
  g.behaviour_to_text_strict = b2t.get(false).r1;
  g.behaviour_to_text_semantic = b2t.get(true).r1;
  return g;
}
}  // namespace

RetrievalReport evaluate_retrieval(const SplitEmbeddings& e, const RetrievalOptions& o) {
  const int n = static_cast<int>(e.text.size());
  CLASP_CHECK(n >= 2 && e.behaviour.size() == e.text.size() && e.labels.size() == e.text.size() &&
                  e.instructions.size() == e.text.size(),
              "retrieval needs at least 2 episodes, each with both embeddings, a label and an "
              "instruction (got ", e.text.size(), " texts, ", e.behaviour.size(), " behaviours, ",
              e.labels.size(), " labels, ", e.instructions.size(), " instructions)");
  Rng rng(o.seed);
  const bool sample = o.score == RetrievalScore::kSample;
  const MatF t = stack(e.text, sample, rng), b = stack(e.behaviour, sample, rng);
  const Eigen::VectorXf st = sigma_sq(e.text), sb = sigma_sq(e.behaviour);
  const RetrievalScore s = sample ? RetrievalScore::kInnerProduct : o.score;
  const MatF t2b = score_matrix(t, b, st, sb, s);  // (text i, behaviour j)
  const MatF b2t = score_matrix(b, t, sb, st, s);
  RetrievalReport r;
  r.items = n;
  r.score = score_name(o.score);
  DirectionCounts ct, cb;
  const bool whole = o.gallery <= 0 || o.gallery >= n;
  r.gallery = whole ? n : o.gallery;
  r.galleries = whole ? 1 : o.galleries;
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  std::vector<ItemInfo> info(static_cast<size_t>(n));
  int subgroup_items[kNumSubgroups] = {}, family_items[sim::kNumTaskFamilies] = {};
  for (int i = 0; i < n; ++i) {
    const sim::SemanticLabel& l = e.labels[i];
    ItemInfo& it = info[i];
    it.key = l.key();
    it.subgroup = sim::label_held_out(l)                      ? kHeldOutLabel
                  : sim::phrasing_held_out(e.instructions[i]) ? kHeldOutPhrasing
                                                              : kSeen;
    it.family = static_cast<int>(l.family);
    CLASP_CHECK(it.family >= 0 && it.family < sim::kNumTaskFamilies, "retrieval: item ", i,
                " has an unknown task family");
    ++subgroup_items[it.subgroup];
    ++family_items[it.family];
  }
  for (int g = 0; g < r.galleries; ++g) {
    std::vector<int> gallery = all;
    if (!whole) {
      rng.shuffle(gallery);
      gallery.resize(static_cast<size_t>(r.gallery));
    }
    count(t2b, gallery, e.labels, info, ct);
    count(b2t, gallery, e.labels, info, cb);
  }
  r.text_to_behaviour_strict = ct.all.get(false);
  r.text_to_behaviour_semantic = ct.all.get(true);
  r.behaviour_to_text_strict = cb.all.get(false);
  r.behaviour_to_text_semantic = cb.all.get(true);
  r.text_to_behaviour_r5_misses = sorted_misses(ct.r5_misses);
  r.behaviour_to_text_r5_misses = sorted_misses(cb.r5_misses);
  r.text_to_behaviour_fields = ct.all.fields();
  r.behaviour_to_text_fields = cb.all.fields();
  for (int g = 0; g < kNumSubgroups; ++g)
    if (subgroup_items[g] > 0)
      r.by_subgroup.push_back(
          group_recall(kSubgroupNames[g], subgroup_items[g], ct.subgroup[g], cb.subgroup[g]));
  for (int f = 0; f < sim::kNumTaskFamilies; ++f)
    if (family_items[f] > 0)
      r.by_family.push_back(group_recall(std::string(sim::family_name(sim::TaskFamily(f))),
                                         family_items[f], ct.family[f], cb.family[f]));
  return r;
}

nlohmann::json RetrievalReport::to_json() const {
  auto rk = [](const RecallAtK& x) {
    return nlohmann::json{{"R@1", x.r1}, {"R@5", x.r5}, {"R@10", x.r10}};
  };
  auto fa = [](const FieldAgreement& x) {
    return nlohmann::json{{"family", x.family}, {"block", x.block}, {"target", x.target}};
  };
  auto groups = [](const std::vector<GroupRecall>& gs) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& g : gs)
      j[g.name] = {{"items", g.items},
                   {"text_to_behaviour", {{"strict_R@1", g.text_to_behaviour_strict},
                                          {"semantic_R@1", g.text_to_behaviour_semantic}}},
                   {"behaviour_to_text", {{"strict_R@1", g.behaviour_to_text_strict},
                                          {"semantic_R@1", g.behaviour_to_text_semantic}}}};
    return j;
  };
  auto misses = [](const std::vector<std::pair<std::string, int>>& m) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& [key, n] : m) j.push_back({{"label", key}, {"queries", n}});
    return j;
  };
  return {{"gallery", gallery},
          {"galleries", galleries},
          {"items", items},
          {"score", score},
          {"text_to_behaviour",
           {{"strict", rk(text_to_behaviour_strict)},
            {"semantic", rk(text_to_behaviour_semantic)},
            {"top1_fields", fa(text_to_behaviour_fields)},
            {"r5_misses", misses(text_to_behaviour_r5_misses)}}},
          {"behaviour_to_text",
           {{"strict", rk(behaviour_to_text_strict)},
            {"semantic", rk(behaviour_to_text_semantic)},
            {"top1_fields", fa(behaviour_to_text_fields)},
            {"r5_misses", misses(behaviour_to_text_r5_misses)}}},
          {"by_subgroup", groups(by_subgroup)},
          {"by_family", groups(by_family)}};
}

}  // namespace clasp::models
