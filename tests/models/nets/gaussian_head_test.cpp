// nets/gaussian_head: with sigma_detach, the sigma loss trains only the last layer's sigma columns.
#include "models/nets/gaussian_head.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/models/nets/tiny_net.h"
#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

using test_nets::tiny_batch;
using test_nets::tiny_config;

// sigma_detach: the sigma half trains the last layer's sigma columns (checked against central
// differences of the whole loss) and nothing below it: dx and the hidden layers' gradients are
// exactly those of the mean's loss alone.
TEST(Nets, GaussianHeadSigmaDetachStopsAtLastLayer) {
  GaussianHeadConfig hc;
  hc.in_dim = 6;
  hc.hidden = 10;
  hc.embed_dim = 4;
  hc.sigma_init_raw = -1.0;
  GaussianHeadConfig dc = hc;
  dc.sigma_detach = true;
  Rng r1(3), r2(3);
  GaussianHeadT<double> shared("head", hc, r1), detached("head", dc, r2);
  const MatD x = test::random_matrix(5, 6, 11);
  const MatD rm = test::random_matrix(5, 4, 12), rs = test::random_matrix(5, 4, 13);
  auto run = [&](GaussianHeadT<double>& head, const MatD& dsigma, MatD& dx) {
    GaussianOut<double> out;
    typename GaussianHeadT<double>::Cache cache;
    head.forward(x, out, cache);
    head.backward(cache, rm, dsigma, dx);
  };
  MatD dx_mean_only, dx_detached;
  run(shared, MatD::Zero(5, 4), dx_mean_only);
  run(detached, rs, dx_detached);
  EXPECT_GT(dx_mean_only.norm(), 0.0);
  EXPECT_LT((dx_detached - dx_mean_only).norm(), 1e-12);

  ParamList<double> ps, pd;
  shared.collect(ps);
  detached.collect(pd);
  ASSERT_EQ(ps.size(), pd.size());
  std::vector<Parameter<double>*> last;
  for (size_t i = 0; i < pd.size(); ++i) {
    const bool is_last = pd[i]->name.find(".fc2.") != std::string::npos;
    if (is_last) {
      last.push_back(pd[i]);
      // The sigma columns get the sigma loss's gradient; the mean columns only the mean's.
      const long d = hc.embed_dim;
      EXPECT_GT((pd[i]->grad.rightCols(d) - ps[i]->grad.rightCols(d)).norm(), 1e-6) << pd[i]->name;
      EXPECT_LT((pd[i]->grad.leftCols(d) - ps[i]->grad.leftCols(d)).norm(), 1e-12) << pd[i]->name;
    } else {
      EXPECT_LT((pd[i]->grad - ps[i]->grad).norm(), 1e-12) << pd[i]->name;
    }
  }
  ASSERT_EQ(last.size(), 2u);  // weight and bias
  auto loss = [&] {
    GaussianOut<double> o;
    typename GaussianHeadT<double>::Cache c;
    detached.forward(x, o, c);
    return test::weighted_sum(o.mu, rm) + test::weighted_sum(o.sigma, rs);
  };
  const auto res = test::gradcheck(loss, test::param_targets(last));
  EXPECT_TRUE(res.ok) << res.worst;
  EXPECT_GT(res.checked, 40u);
}

}  // namespace
}  // namespace clasp::models
