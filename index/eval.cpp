#include "index/eval.h"

#include <algorithm>
#include <unordered_map>

#include "common/error.h"

namespace clasp::index {

EvalResult evaluate(const Searcher& search, const std::function<std::string(uint64_t)>& label_of,
                    const std::vector<uint64_t>& all_ids, const std::vector<EvalQuery>& queries,
                    std::vector<size_t> ks, size_t depth) {
  CLASP_CHECK(!ks.empty(), "evaluate: no k given");
  std::sort(ks.begin(), ks.end());
  CLASP_CHECK(ks.front() >= 1 && depth >= ks.back(), "evaluate: need 1 <= k <= depth");
  std::unordered_map<uint64_t, std::string> labels;
  std::unordered_map<std::string, size_t> label_count;
  labels.reserve(all_ids.size());
  for (uint64_t id : all_ids) {
    auto l = label_of(id);
    ++label_count[l];
    labels.emplace(id, std::move(l));
  }
  EvalResult r;
  r.ks = ks;
  r.depth = depth;
  r.queries = queries.size();
  r.recall_strict.assign(ks.size(), 0.0);
  r.recall_semantic.assign(ks.size(), 0.0);
  if (queries.empty()) return r;
  for (const EvalQuery& q : queries) {
    const auto hits = search(q.query, depth);
    size_t first_strict = SIZE_MAX, first_sem = SIZE_MAX, rel = 0;
    double ap = 0.0;
    for (size_t i = 0; i < hits.size(); ++i) {
      if (hits[i].id == q.target_id && first_strict == SIZE_MAX) first_strict = i;
      const auto it = labels.find(hits[i].id);
      const bool relevant = it != labels.end() && it->second == q.label;
      if (relevant) {
        if (first_sem == SIZE_MAX) first_sem = i;
        ++rel;
        ap += double(rel) / double(i + 1);
      }
    }
    const auto c = label_count.find(q.label);
    const size_t total_rel = c == label_count.end() ? 0 : c->second;
    if (total_rel) r.map += ap / double(std::min(total_rel, depth));
    for (size_t j = 0; j < ks.size(); ++j) {
      r.recall_strict[j] += first_strict < ks[j];
      r.recall_semantic[j] += first_sem < ks[j];
    }
  }
  const double nq = double(queries.size());
  for (size_t j = 0; j < ks.size(); ++j) r.recall_strict[j] /= nq, r.recall_semantic[j] /= nq;
  r.map /= nq;
  return r;
}

EvalResult evaluate(const Index& index, const std::vector<EvalQuery>& queries, std::vector<size_t> ks,
                    const SearchParams& params, size_t depth) {
  const Searcher s = [&](const GaussianView& q, size_t k) { return index.search_one(q, k, params); };
  const auto label = [&](uint64_t id) {
    const auto it = index.get(id);
    return it ? it->meta.label : std::string();
  };
  return evaluate(s, label, index.ids(), queries, std::move(ks), depth);
}

}  // namespace clasp::index
