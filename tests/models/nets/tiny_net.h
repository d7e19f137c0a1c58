// The tiny CLASP network and batch the nets tests share (gradient checks need small shapes).
#pragma once

#include "models/nets/clasp_net.h"
#include "tests/support/gradcheck.h"

namespace clasp::models::test_nets {

inline ClaspNetConfig tiny_config(bool distributional, double dropout) {
  ClaspNetConfig c;
  c.text.vocab = 9;
  c.text.transformer = {8, 1, 2, 16, dropout};
  c.behaviour.in_dim = 5;
  c.behaviour.transformer = {8, 2, 2, 12, dropout};
  GaussianHeadConfig h;
  h.hidden = 10;
  h.embed_dim = 4;
  h.sigma_init_raw = -1.0;
  c.text.head = c.behaviour.head = h;
  c.distributional = distributional;
  c.kl_weight = 0.05;
  c.init_temperature = 0.5;
  return c;
}

inline ClaspBatch<double> tiny_batch() {
  ClaspBatch<double> b;
  b.tokens = {{2, 5, 6, 3}, {2, 7, 3}, {2, 8, 4, 4, 3}};
  b.layout = SeqLayout::from_lengths({3, 4, 2});
  b.steps = test::random_matrix(b.layout.rows(), 5, 77);
  return b;
}

}  // namespace clasp::models::test_nets
