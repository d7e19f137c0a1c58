// Batch retrieval evaluation of a query set against an index:
//   strict R@k    fraction of queries whose target id is among the top k
//   semantic R@k  fraction of queries with at least one top-k item whose metadata label equals
//                 the query's label (any paraphrase / episode of the same behaviour counts)
//   mAP@depth     mean over queries of AP = (1/min(R, depth)) * sum over relevant ranks i <= depth
//                 of precision@i, with relevance = label match and R = relevant items in the index
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "index/index.h"

namespace clasp::index {

struct EvalQuery {
  GaussianView query;
  uint64_t target_id = ~0ull;  // for strict recall; ~0 = none (such queries count as misses)
  std::string label;           // for semantic recall and mAP
};

struct EvalResult {
  std::vector<size_t> ks;
  std::vector<double> recall_strict, recall_semantic;  // one per k
  double map = 0.0;
  size_t depth = 0, queries = 0;
};

/// Ranked hits for one query, best first (an Index, or a reranker).
using Searcher = std::function<std::vector<Hit>(const GaussianView& query, size_t k)>;

/// Evaluates `search` on queries; `label_of` maps an item id to its label (e.g. through
/// Index::get). Throws kInvalidArgument for empty ks or depth < max k.
EvalResult evaluate(const Searcher& search, const std::function<std::string(uint64_t)>& label_of,
                    const std::vector<uint64_t>& all_ids, const std::vector<EvalQuery>& queries,
                    std::vector<size_t> ks, size_t depth = 100);

/// The same against an index, with `params` for every query.
EvalResult evaluate(const Index& index, const std::vector<EvalQuery>& queries, std::vector<size_t> ks,
                    const SearchParams& params = {}, size_t depth = 100);

}  // namespace clasp::index
