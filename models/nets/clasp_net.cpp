#include "models/nets/clasp_net.h"

#include <cmath>
#include <vector>

#include "models/losses/clip_loss.h"
#include "models/losses/gaussian.h"

namespace clasp::models {

namespace {

// What one batch's forward keeps for its backward.
template <typename S>
struct Pass {
  GaussianOut<S> gt, gb;  // text rows: the B paired texts, then the negatives
  typename TextEncoderT<S>::Cache ct;
  typename BehaviourEncoderT<S>::Cache cb;
  Eigen::Index pairs = 0;  // B
  int samples = 1;
  std::vector<Mat<S>> zt, zb, et, eb;  // per sample: the embeddings and their noise
  std::vector<ClipLossCache<S>> cc;
  Mat<S> dmt, dst, dmb, dsb;  // gradients of the means and sigmas, text and behaviour
  Mat<S> dxt, dxb;            // the extra terms' gradients of sample 0
};

template <typename S>
void encode(ClaspNetT<S>& net, const ClaspBatch<S>& batch, Rng* drop, Pass<S>& p) {
  p.pairs = static_cast<Eigen::Index>(batch.tokens.size());
  if (batch.negative_tokens.empty()) {
    net.text().forward(batch.tokens, p.gt, p.ct, drop);
  } else {  // the negatives are rows B.. of the text side: one encoder pass over all of them
    std::vector<std::vector<int>> texts = batch.tokens;
    texts.insert(texts.end(), batch.negative_tokens.begin(), batch.negative_tokens.end());
    net.text().forward(texts, p.gt, p.ct, drop);
  }
  net.behaviour().forward(batch.steps, batch.layout, p.gb, p.cb, drop);
}

// The CLIP term, averaged over the samples. One (z_text, z_behaviour) pair per sample; sample 0
// is drawn first (et then eb), so one sample reproduces the single-sample objective draw for draw.
template <typename S>
double clip_forward(ClaspNetT<S>& net, Rng& eps_rng, Pass<S>& p) {
  const bool distributional = net.config().distributional;
  const int samples = distributional ? net.config().samples : 1;
  p.samples = samples;
  p.zt.resize(samples), p.zb.resize(samples), p.et.resize(samples), p.eb.resize(samples);
  p.cc.resize(samples);
  double clip = 0;
  for (int k = 0; k < samples; ++k) {
    if (distributional) {
      p.et[k] = standard_normal<S>(p.gt.mu.rows(), p.gt.mu.cols(), eps_rng);
      p.eb[k] = standard_normal<S>(p.gb.mu.rows(), p.gb.mu.cols(), eps_rng);
      reparam_forward(p.gt.mu, p.gt.sigma, p.et[k], p.zt[k]);
      reparam_forward(p.gb.mu, p.gb.sigma, p.eb[k], p.zb[k]);
    } else {
      p.zt[k] = p.gt.mu;
      p.zb[k] = p.gb.mu;
    }
    clip += clip_loss_forward(p.zt[k], p.zb[k], net.log_scale().value(0, 0), p.cc[k]);
  }
  return clip / samples;
}

// The KL terms (weight kl_weight * b1), with their gradients when `backward`.
template <typename S>
void regularise(const ClaspNetT<S>& net, const ClaspBatch<S>& batch, S b1, bool backward, Pass<S>& p,
                ClaspLosses& l) {
  const S w = static_cast<S>(net.config().kl_weight) * b1;
  const Eigen::Index pairs = p.pairs;
  p.dmt = Mat<S>::Zero(p.gt.mu.rows(), p.gt.mu.cols()), p.dst = p.dmt;
  p.dmb = Mat<S>::Zero(p.gb.mu.rows(), p.gb.mu.cols()), p.dsb = p.dmb;
  if (batch.negative_tokens.empty()) {
    l.kl_text = kl_standard_normal<S>(p.gt.mu, p.gt.sigma, backward ? w : S(0), &p.dmt, &p.dst);
  } else {  // the KL regularises the paired texts only: negatives enter the CLIP term alone
    Mat<S> dm = Mat<S>::Zero(pairs, p.gt.mu.cols()), ds = dm;
    l.kl_text = kl_standard_normal<S>(Mat<S>(p.gt.mu.topRows(pairs)), Mat<S>(p.gt.sigma.topRows(pairs)),
                                      backward ? w : S(0), &dm, &ds);
    p.dmt.topRows(pairs) = dm;
    p.dst.topRows(pairs) = ds;
  }
  l.kl_behaviour = kl_standard_normal<S>(p.gb.mu, p.gb.sigma, backward ? w : S(0), &p.dmb, &p.dsb);
}

// The extra terms of `aux` on sample 0 of the paired rows: their loss joins the total, their
// gradients wait for the backward pass.
template <typename S>
void add_extra_terms(const AuxLoss<S>& aux, Pass<S>& p, ClaspLosses& l) {
  const Eigen::Index pairs = p.pairs;
  p.dxt = Mat<S>::Zero(p.gt.mu.rows(), p.gt.mu.cols());
  p.dxb = Mat<S>::Zero(p.gb.mu.rows(), p.gb.mu.cols());
  if (!aux.terms) return;
  Mat<S> dxt_pairs = Mat<S>::Zero(pairs, p.gt.mu.cols());
  l.extra = aux.terms(Mat<S>(p.zt[0].topRows(pairs)), p.zb[0], dxt_pairs, p.dxb);
  CLASP_CHECK(dxt_pairs.rows() == pairs && dxt_pairs.cols() == p.gt.mu.cols() &&
                  p.dxb.rows() == p.gb.mu.rows() && p.dxb.cols() == p.gb.mu.cols(),
              "CLASP batch: extra-loss gradients have the wrong shape");
  p.dxt.topRows(pairs) = dxt_pairs;
  l.total += l.extra;
}

// Every sample's CLIP gradient (weight b1 / samples), plus the extra terms' on sample 0, through
// the reparameterisation into both encoders.
template <typename S>
void backpropagate(ClaspNetT<S>& net, S b1, Pass<S>& p) {
  const bool distributional = net.config().distributional;
  const S per_sample = b1 / static_cast<S>(p.samples);
  for (int k = 0; k < p.samples; ++k) {
    Mat<S> dzt, dzb;
    S dls = 0;
    clip_loss_backward(p.cc[k], dzt, dzb, dls);
    dzt *= per_sample;
    dzb *= per_sample;
    if (k == 0) {
      dzt += p.dxt;
      dzb += p.dxb;
    }
    if (net.config().learn_temperature) net.log_scale().grad(0, 0) += per_sample * dls;
    if (distributional) {
      reparam_backward(p.et[k], dzt, p.dmt, p.dst);
      reparam_backward(p.eb[k], dzb, p.dmb, p.dsb);
    } else {
      p.dmt += dzt;
      p.dmb += dzb;
    }
  }
  net.text().backward(p.ct, p.dmt, p.dst);
  net.behaviour().backward(p.cb, p.dmb, p.dsb);
}

}  // namespace

template <typename S>
ClaspNetT<S>::ClaspNetT(const ClaspNetConfig& c, Rng& rng)
    : config_(c), text_("text", c.text, rng), behaviour_("behaviour", c.behaviour, rng),
      log_scale_("log_scale", 1, 1, false) {
  CLASP_CHECK(c.text.head.embed_dim == c.behaviour.head.embed_dim,
              "text and behaviour embeddings must have the same width (", c.text.head.embed_dim,
              " vs ", c.behaviour.head.embed_dim, ")");
  CLASP_CHECK(c.init_temperature > 0, "temperature must be positive");
  CLASP_CHECK(c.samples >= 1, "CLASP: samples per side must be >= 1, got ", c.samples);
  log_scale_.value(0, 0) = static_cast<S>(-std::log(c.init_temperature));
}

template <typename S>
ClaspLosses ClaspNetT<S>::compute(const ClaspBatch<S>& batch, uint64_t seed, bool train,
                                  bool backward) {
  return compute(batch, seed, train, backward, AuxLoss<S>{});
}

template <typename S>
ClaspLosses ClaspNetT<S>::compute(const ClaspBatch<S>& batch, uint64_t seed, bool train,
                                  bool backward, const AuxLoss<S>& aux) {
  CLASP_CHECK(aux.align_weight >= 0, "CLASP batch: negative alignment weight");
  CLASP_CHECK(static_cast<int>(batch.tokens.size()) == batch.layout.batch,
              "CLASP batch: ", batch.tokens.size(), " texts for ", batch.layout.batch,
              " behaviours");
  Rng drop_rng = Rng::stream(seed, 1);
  Rng eps_rng = Rng::stream(seed, 2);
  Pass<S> p;
  encode(*this, batch, train ? &drop_rng : nullptr, p);
  ClaspLosses l;
  l.clip = clip_forward(*this, eps_rng, p);
  regularise(*this, batch, static_cast<S>(aux.align_weight), backward, p, l);
  l.total = aux.align_weight * (l.clip + config_.kl_weight * (l.kl_text + l.kl_behaviour));
  add_extra_terms(aux, p, l);
  l.temperature = std::exp(-static_cast<double>(log_scale_.value(0, 0)));
  l.sigma_text = static_cast<double>(p.gt.sigma.topRows(p.pairs).mean());
  l.sigma_behaviour = static_cast<double>(p.gb.sigma.mean());
  if (!backward) return l;
  backpropagate(*this, static_cast<S>(aux.align_weight), p);
  return l;
}

template <typename S>
void ClaspNetT<S>::collect(ParamList<S>& out) {
  text_.collect(out);
  behaviour_.collect(out);
  out.push_back(&log_scale_);  // always listed (checkpoints); never gets a gradient when fixed
}

template <typename S>
void ClaspNetT<S>::clamp_scale() {
  const S mx = static_cast<S>(std::log(config_.max_scale));
  if (log_scale_.value(0, 0) > mx) log_scale_.value(0, 0) = mx;
}

template class ClaspNetT<float>;
template class ClaspNetT<double>;

}  // namespace clasp::models
