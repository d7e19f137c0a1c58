// AdamW (decoupled weight decay, Loshchilov & Hutter) over a ParamList<float>, with global-norm
// gradient clipping and a warm-up + decay learning-rate schedule. Moments live in the Parameters
// themselves (Parameter::m, v), so the optimiser holds no pointers between steps and its state is
// saved with the parameters by the checkpoint code.
#pragma once

#include <cstdint>
#include <string_view>

#include "models/core/parameter.h"

namespace clasp::models {

struct AdamWConfig {
  double lr = 1e-3;            // peak learning rate
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
  double weight_decay = 0.01;  // decoupled: value -= lr * wd * value (only Parameter::decay)
  double clip_norm = 1.0;      // global L2 norm bound on the gradients; <= 0 disables clipping
};

enum class DecayKind { kCosine, kLinear, kConstant };
DecayKind parse_decay(std::string_view name);  // "cosine" | "linear" | "constant"

/// Linear warm-up from 0 over `warmup` steps, then decay to `min_ratio * lr` at `total`.
struct LrSchedule {
  double lr = 1e-3;
  int64_t warmup = 0;
  int64_t total = 1;
  DecayKind kind = DecayKind::kCosine;
  double min_ratio = 0.0;

  /// Learning rate for step `step` (0-based).
  double at(int64_t step) const;
};

/// Scales all gradients so their global L2 norm is at most max_norm; returns the norm before.
double clip_grad_norm(const ParamList<float>& params, double max_norm);

class AdamW {
 public:
  explicit AdamW(AdamWConfig config = {}) : config_(config) {}

  /// One update with learning rate `lr` (clips first when config.clip_norm > 0). Returns the
  /// gradient norm before clipping. A non-finite gradient norm is refused (clasp::Error) without
  /// touching the parameters, so one bad batch cannot poison a run.
  double step(const ParamList<float>& params, double lr);

  int64_t steps() const { return t_; }
  void set_steps(int64_t t) { t_ = t; }  // resume
  const AdamWConfig& config() const { return config_; }

 private:
  AdamWConfig config_;
  int64_t t_ = 0;
};

}  // namespace clasp::models
