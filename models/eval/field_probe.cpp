#include "models/eval/field_probe.h"

#include <algorithm>
#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "sim/split.h"

namespace clasp::models {
namespace {

MatF means(const std::vector<GaussianEmbedding>& g) {
  const Eigen::Index n = static_cast<Eigen::Index>(g.size());
  const Eigen::Index d = n ? static_cast<Eigen::Index>(g[0].mean.size()) : 0;
  MatF m(n, d);
  for (Eigen::Index i = 0; i < n; ++i) {
    CLASP_CHECK(static_cast<Eigen::Index>(g[i].mean.size()) == d,
                "field probe: embeddings of different widths");
    for (Eigen::Index c = 0; c < d; ++c) m(i, c) = g[i].mean[c];
  }
  return m;
}

// The three fields as comparable strings; the target is everything after the pushed block.
std::array<std::string, 3> fields(const sim::SemanticLabel& l) {
  std::string target = std::to_string(l.target_block) + "|" + l.location + "|";
  for (int b : l.avoid_blocks) target += std::to_string(b) + ",";
  return {std::string(sim::family_name(l.family)), std::to_string(l.block), target};
}

void check(const SplitEmbeddings& e, const char* what) {
  CLASP_CHECK(!e.text.empty() && e.text.size() == e.behaviour.size() &&
                  e.labels.size() == e.text.size() && e.instructions.size() == e.text.size(),
              "field probe: the ", what, " split needs episodes with both embeddings, a label and "
              "an instruction each");
}
}  // namespace

FieldProbe probe_fields(const SplitEmbeddings& ref, const SplitEmbeddings& test, int k) {
  check(ref, "reference");
  check(test, "test");
  const int nr = static_cast<int>(ref.text.size());
  CLASP_CHECK(k >= 1 && k <= nr, "field probe: k must be in [1, ", nr, "], got ", k);
  const MatF rt = means(ref.text), rb = means(ref.behaviour);
  const MatF tt = means(test.text), tb = means(test.behaviour);
  CLASP_CHECK(rt.cols() == tt.cols() && rb.cols() == tb.cols() && rt.cols() == rb.cols(),
              "field probe: reference and test embeddings differ in width");
  std::vector<std::array<std::string, 3>> ref_fields;
  for (const auto& l : ref.labels) ref_fields.push_back(fields(l));
  std::vector<int> subgroup;
  static constexpr const char* kGroups[3] = {"held_out_label", "held_out_phrasing", "seen"};
  for (size_t i = 0; i < test.labels.size(); ++i)
    subgroup.push_back(sim::label_held_out(test.labels[i])                 ? 0
                       : sim::phrasing_held_out(test.instructions[i]) ? 1
                                                                           : 2);
  struct Probe {
    const char* name;
    const MatF *query, *refs;
  };
  const Probe probes[4] = {{"text->text", &tt, &rt},
                           {"behaviour->behaviour", &tb, &rb},
                           {"behaviour->text", &tb, &rt},
                           {"text->behaviour", &tt, &rb}};
  FieldProbe out;
  out.k = k;
  out.references = nr;
  std::vector<int> order(static_cast<size_t>(nr));
  for (const Probe& p : probes) {
    const MatF score = *p.query * p.refs->transpose();
    double hits[3][3] = {}, items[3] = {};
    for (Eigen::Index i = 0; i < score.rows(); ++i) {
      std::iota(order.begin(), order.end(), 0);
      std::partial_sort(order.begin(), order.begin() + k, order.end(), [&](int a, int b) {
        return score(i, a) != score(i, b) ? score(i, a) > score(i, b) : a < b;
      });
      const auto truth = fields(test.labels[static_cast<size_t>(i)]);
      const int g = subgroup[static_cast<size_t>(i)];
      items[g] += 1;
      for (int f = 0; f < 3; ++f) {
        std::map<std::string, double> votes;  // a tie goes to the nearer neighbours
        for (int n = 0; n < k; ++n)
          votes[ref_fields[static_cast<size_t>(order[n])][f]] += 1.0 + 1e-3 * score(i, order[n]);
        const auto best = std::max_element(votes.begin(), votes.end(),
                                           [](auto& a, auto& b) { return a.second < b.second; });
        hits[g][f] += best->first == truth[f];
      }
    }
    for (int g = 0; g < 3; ++g)
      if (items[g] > 0)
        out.rows.push_back({p.name, kGroups[g], static_cast<int>(items[g]),
                            100.0 * hits[g][0] / items[g], 100.0 * hits[g][1] / items[g],
                            100.0 * hits[g][2] / items[g]});
  }
  return out;
}

nlohmann::json FieldProbe::to_json() const {
  nlohmann::json r = nlohmann::json::array();
  for (const auto& row : rows)
    r.push_back({{"probe", row.probe}, {"subgroup", row.subgroup}, {"items", row.items},
                 {"family", row.family}, {"block", row.block}, {"target", row.target}});
  return {{"k", k}, {"references", references}, {"rows", r}};
}

}  // namespace clasp::models
