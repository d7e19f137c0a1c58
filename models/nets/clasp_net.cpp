#include "models/nets/clasp_net.h"

#include <cmath>
#include <vector>

#include "models/losses/clip_loss.h"
#include "models/losses/gaussian.h"

namespace clasp::models {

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
  Rng* drop = train ? &drop_rng : nullptr;
  GaussianOut<S> gt, gb;
  typename TextEncoderT<S>::Cache ct;
  typename BehaviourEncoderT<S>::Cache cb;
  const Eigen::Index pairs = static_cast<Eigen::Index>(batch.tokens.size());
  if (batch.negative_tokens.empty()) {
    text_.forward(batch.tokens, gt, ct, drop);
  } else {  // the negatives are rows B.. of the text side: one encoder pass over all of them
    std::vector<std::vector<int>> texts = batch.tokens;
    texts.insert(texts.end(), batch.negative_tokens.begin(), batch.negative_tokens.end());
    text_.forward(texts, gt, ct, drop);
  }
  behaviour_.forward(batch.steps, batch.layout, gb, cb, drop);
  // One (z_text, z_behaviour) pair per sample; sample 0 is drawn first (et then eb), so one
  // sample reproduces the single-sample objective draw for draw.
  const int samples = config_.distributional ? config_.samples : 1;
  std::vector<Mat<S>> zt(samples), zb(samples), et(samples), eb(samples);
  std::vector<ClipLossCache<S>> cc(samples);
  ClaspLosses l;
  for (int k = 0; k < samples; ++k) {
    if (config_.distributional) {
      et[k] = standard_normal<S>(gt.mu.rows(), gt.mu.cols(), eps_rng);
      eb[k] = standard_normal<S>(gb.mu.rows(), gb.mu.cols(), eps_rng);
      reparam_forward(gt.mu, gt.sigma, et[k], zt[k]);
      reparam_forward(gb.mu, gb.sigma, eb[k], zb[k]);
    } else {
      zt[k] = gt.mu;
      zb[k] = gb.mu;
    }
    l.clip += clip_loss_forward(zt[k], zb[k], log_scale_.value(0, 0), cc[k]);
  }
  l.clip /= samples;
  const S b1 = static_cast<S>(aux.align_weight);
  const S w = static_cast<S>(config_.kl_weight) * b1;
  Mat<S> dmt = Mat<S>::Zero(gt.mu.rows(), gt.mu.cols()), dst = dmt;
  Mat<S> dmb = Mat<S>::Zero(gb.mu.rows(), gb.mu.cols()), dsb = dmb;
  if (batch.negative_tokens.empty()) {
    l.kl_text = kl_standard_normal<S>(gt.mu, gt.sigma, backward ? w : S(0), &dmt, &dst);
  } else {  // the KL regularises the paired texts only: negatives enter the CLIP term alone
    Mat<S> dm = Mat<S>::Zero(pairs, gt.mu.cols()), ds = dm;
    l.kl_text = kl_standard_normal<S>(Mat<S>(gt.mu.topRows(pairs)), Mat<S>(gt.sigma.topRows(pairs)),
                                      backward ? w : S(0), &dm, &ds);
    dmt.topRows(pairs) = dm;
    dst.topRows(pairs) = ds;
  }
  l.kl_behaviour = kl_standard_normal<S>(gb.mu, gb.sigma, backward ? w : S(0), &dmb, &dsb);
  l.total = aux.align_weight * (l.clip + config_.kl_weight * (l.kl_text + l.kl_behaviour));
  Mat<S> dxt = Mat<S>::Zero(gt.mu.rows(), gt.mu.cols());
  Mat<S> dxb = Mat<S>::Zero(gb.mu.rows(), gb.mu.cols());
  if (aux.terms) {
    Mat<S> dxt_pairs = Mat<S>::Zero(pairs, gt.mu.cols());
    l.extra = aux.terms(Mat<S>(zt[0].topRows(pairs)), zb[0], dxt_pairs, dxb);
    CLASP_CHECK(dxt_pairs.rows() == pairs && dxt_pairs.cols() == gt.mu.cols() &&
                    dxb.rows() == gb.mu.rows() && dxb.cols() == gb.mu.cols(),
                "CLASP batch: extra-loss gradients have the wrong shape");
    dxt.topRows(pairs) = dxt_pairs;
    l.total += l.extra;
  }
  l.temperature = std::exp(-static_cast<double>(log_scale_.value(0, 0)));
  l.sigma_text = static_cast<double>(gt.sigma.topRows(pairs).mean());
  l.sigma_behaviour = static_cast<double>(gb.sigma.mean());
  if (!backward) return l;
  const S per_sample = b1 / static_cast<S>(samples);
  for (int k = 0; k < samples; ++k) {
    Mat<S> dzt, dzb;
    S dls = 0;
    clip_loss_backward(cc[k], dzt, dzb, dls);
    dzt *= per_sample;
    dzb *= per_sample;
    if (k == 0) {
      dzt += dxt;
      dzb += dxb;
    }
    if (config_.learn_temperature) log_scale_.grad(0, 0) += per_sample * dls;
    if (config_.distributional) {
      reparam_backward(et[k], dzt, dmt, dst);
      reparam_backward(eb[k], dzb, dmb, dsb);
    } else {
      dmt += dzt;
      dmb += dzb;
    }
  }
  text_.backward(ct, dmt, dst);
  behaviour_.backward(cb, dmb, dsb);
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
