#include "models/optim/adamw.h"

#include <cmath>
#include <numbers>

namespace clasp::models {

DecayKind parse_decay(std::string_view name) {
  if (name == "cosine") return DecayKind::kCosine;
  if (name == "linear") return DecayKind::kLinear;
  if (name == "constant") return DecayKind::kConstant;
  CLASP_CHECK(false, "unknown learning-rate decay '", name, "' (cosine, linear, constant)");
  return DecayKind::kConstant;
}

double LrSchedule::at(int64_t step) const {
  if (warmup > 0 && step < warmup) return lr * static_cast<double>(step + 1) / warmup;
  if (kind == DecayKind::kConstant || total <= warmup) return lr;
  const double p = std::min(1.0, static_cast<double>(step - warmup) / (total - warmup));
  const double f = kind == DecayKind::kCosine ? 0.5 * (1.0 + std::cos(std::numbers::pi * p))
                                              : 1.0 - p;
  return lr * (min_ratio + (1.0 - min_ratio) * f);
}

namespace {
double grad_norm(const ParamList<float>& params) {
  double sq = 0.0;
  for (const auto* p : params) sq += p->grad.cast<double>().squaredNorm();
  return std::sqrt(sq);
}
}  // namespace

double clip_grad_norm(const ParamList<float>& params, double max_norm) {
  const double norm = grad_norm(params);
  if (max_norm > 0 && norm > max_norm) {
    const float s = static_cast<float>(max_norm / (norm + 1e-12));
    for (auto* p : params) p->grad *= s;
  }
  return norm;
}

double AdamW::step(const ParamList<float>& params, double lr) {
  const double norm = grad_norm(params);
  CLASP_CHECK(std::isfinite(norm), "AdamW: non-finite gradient norm at step ", t_,
              "; refusing the update");
  if (config_.clip_norm > 0 && norm > config_.clip_norm) {
    const float s = static_cast<float>(config_.clip_norm / (norm + 1e-12));
    for (auto* p : params) p->grad *= s;
  }
  ++t_;
  const double bc1 = 1.0 - std::pow(config_.beta1, static_cast<double>(t_));
  const double bc2 = 1.0 - std::pow(config_.beta2, static_cast<double>(t_));
  const float b1 = static_cast<float>(config_.beta1), b2 = static_cast<float>(config_.beta2);
  const float step_size = static_cast<float>(lr / bc1);
  const float inv_bc2 = static_cast<float>(1.0 / bc2);
  const float eps = static_cast<float>(config_.eps);
  const float decay = static_cast<float>(lr * config_.weight_decay);
  for (auto* p : params) {
    if (p->m.size() != p->value.size()) {
      p->m = MatF::Zero(p->value.rows(), p->value.cols());
      p->v = MatF::Zero(p->value.rows(), p->value.cols());
    }
    if (p->decay && decay > 0) p->value *= (1.0f - decay);
    p->m = b1 * p->m + (1.0f - b1) * p->grad;
    p->v = b2 * p->v + (1.0f - b2) * p->grad.cwiseProduct(p->grad);
    p->value.array() -=
        step_size * p->m.array() / ((p->v.array() * inv_bc2).sqrt() + eps);
  }
  return norm;
}

}  // namespace clasp::models
