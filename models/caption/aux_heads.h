// The auxiliary heads of CLASP as one trained artefact: the frozen causal LM and the mapper
// (captioner), the RealNVP behaviour prior and the closed-loop policy, with their configuration,
// in one models::Checkpoint file (CLASPMDL container; meta JSON kind "clasp-aux").
//   {
//     "lm":     {"dim":64, "layers":2, "heads":4, "ffn":128, "max_len":40},
//     "mapper": {"prefix_len":10, "layers":2, "heads":4, "ffn":128},
//     "prior":  {"couplings":4, "hidden":128, "hidden_layers":2},
//     "policy": {"hidden":128, "layers":6},
//     "train":  {"lm_steps":800, "caption_steps":1500, "prior_steps":1500, "policy_steps":3000,
//                "batch_size":32, "lr":1e-3, "seed":1, "beta_caption":1.0, "beta_policy":1.0}
//   }
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "models/caption/mapper.h"
#include "models/policy/policy.h"
#include "models/prior/real_nvp.h"

namespace clasp::caption {

struct AuxTrainConfig {
  int lm_steps = 800;        // LM pre-training on the instruction corpus
  int caption_steps = 1500;  // mapper (prefix tuning) on sampled behaviour embeddings
  int prior_steps = 1500;
  int policy_steps = 3000;
  int batch_size = 32;
  double lr = 1e-3;
  uint64_t seed = 1;
  // The paper's beta2, beta3. On a frozen encoder the heads share no parameters, so a beta only
  // scales its head's gradient (Adam makes that nearly a no-op); 0 turns the head's training off
  // (the ablations). They matter once the heads train jointly with the encoders.
  double beta_caption = 1.0;
  double beta_policy = 1.0;
};

struct AuxConfig {
  CausalLmConfig lm;       // vocab is set from the tokenizer
  MapperConfig mapper;     // z_dim, dim set from the encoder and the LM
  prior::RealNvpConfig prior;  // dim, cond_dim set from the encoder and sim::kStateDim
  policy::PolicyConfig policy;  // z_dim, state_dim likewise
  AuxTrainConfig train;

  /// Defaults sized for 2 cores (null JSON: all defaults); unknown keys or bad values -> clasp::Error naming the key.
  static AuxConfig from_json(const nlohmann::json& j);
  nlohmann::json to_json() const;
};

struct AuxHeads {
  AuxConfig config;
  CausalLm lm;
  Mapper mapper;
  prior::RealNvp prior;
  policy::Policy policy;

  /// Fresh heads for a vocabulary of `vocab` tokens and embeddings of width `z_dim`.
  static AuxHeads create(AuxConfig config, int vocab, int z_dim);
  void save(const std::string& path) const;
  /// Loads a file written by save(); foreign, corrupt or mismatched files -> clasp::Error.
  static AuxHeads load(const std::string& path);
  /// Every parameter (for checkpointing), names prefixed "aux.lm", "aux.mapper", ...
  models::ParamList<float> params();
};

}  // namespace clasp::caption
