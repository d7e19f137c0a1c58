#include "tests/support/gradcheck.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "common/rng.h"

namespace clasp::test {

GradCheckResult gradcheck(const std::function<double()>& loss,
                          const std::vector<GradTarget>& targets,
                          const GradCheckOptions& o) {
  GradCheckResult result;
  Rng rng(o.seed);
  for (const GradTarget& t : targets) {
    CLASP_CHECK(t.value && t.grad, "gradcheck: target '", t.name, "' has no data");
    std::vector<size_t> coords(t.size);
    std::iota(coords.begin(), coords.end(), size_t{0});
    if (coords.size() > o.max_coords) {
      rng.shuffle(coords);
      coords.resize(o.max_coords);
      std::sort(coords.begin(), coords.end());
    }
    for (size_t i : coords) {
      if (o.skip && o.skip(t.name, i)) continue;
      const double saved = t.value[i];
      t.value[i] = saved + o.eps;
      const double up = loss();
      t.value[i] = saved - o.eps;
      const double down = loss();
      t.value[i] = saved;
      const double numeric = (up - down) / (2.0 * o.eps);
      const double analytic = t.grad[i];
      const double denom = std::max(std::abs(analytic) + std::abs(numeric), o.abs_floor);
      const double diff = std::abs(analytic - numeric);
      const double rel = diff <= o.abs_tol ? 0.0 : diff / denom;
      ++result.checked;
      if (!(rel <= result.max_rel_error) || result.worst.empty()) {
        if (!(rel <= result.max_rel_error)) result.max_rel_error = std::isfinite(rel) ? rel : 1e30;
        std::ostringstream os;
        os << t.name << "[" << i << "]: analytic " << analytic << ", numeric " << numeric
           << ", rel " << rel;
        result.worst = os.str();
      }
    }
  }
  result.ok = result.checked > 0 && result.max_rel_error <= o.rel_tol;
  return result;
}

GradTarget target(const std::string& name, models::MatD& value, const models::MatD& grad) {
  CLASP_CHECK(value.rows() == grad.rows() && value.cols() == grad.cols(), "gradcheck target '",
              name, "': value ", value.rows(), "x", value.cols(), " vs grad ", grad.rows(), "x",
              grad.cols());
  return {name, value.data(), grad.data(), static_cast<size_t>(value.size())};
}

std::vector<GradTarget> param_targets(const models::ParamList<double>& params) {
  std::vector<GradTarget> out;
  for (auto* p : params) out.push_back(target(p->name, p->value, p->grad));
  return out;
}

double weighted_sum(const models::MatD& y, const models::MatD& r) {
  CLASP_ASSERT(y.rows() == r.rows() && y.cols() == r.cols());
  return y.cwiseProduct(r).sum();
}

models::MatD random_matrix(long rows, long cols, uint64_t seed, double scale) {
  Rng rng(seed);
  models::MatD m(rows, cols);
  for (long i = 0; i < m.size(); ++i) m.data()[i] = scale * rng.normal();
  return m;
}

}  // namespace clasp::test
