// The heads of CLASP as one trained artefact: the frozen causal LM and the mapper (captioner),
// the RealNVP behaviour prior, the closed-loop policy and the optional done head, with their
// configuration (heads_config.h), in one models::Checkpoint file (CLASPMDL container; meta JSON
// kind "clasp-aux", tensors "aux.*": the file format's names). A heads file stands alone or is
// bundled into the model file it was trained on (save_bundle).
#pragma once

#include <string>

#include "models/caption/causal_lm.h"
#include "models/caption/mapper.h"
#include "models/clasp_model.h"
#include "models/heads/heads_config.h"
#include "models/policy/done_head.h"
#include "models/policy/policy.h"
#include "models/prior/real_nvp.h"

namespace clasp::heads {
struct Heads {
  HeadsConfig config;
  caption::CausalLm lm;
  caption::Mapper mapper;
  prior::RealNvp prior;
  policy::Policy policy;
  policy::DoneHead done;  // only when config.done.enabled

  /// Fresh heads for a vocabulary of `vocab` tokens and embeddings of width `z_dim`.
  static Heads create(HeadsConfig config, int vocab, int z_dim);
  void save(const std::string& path) const;
  /// Loads a file written by save() or a model bundle (save_bundle); foreign, corrupt or
  /// mismatched files, or a model file without heads -> clasp::Error.
  static Heads load(const std::string& path);
  /// True when `path` is a model file that carries heads (save_bundle); I/O errors -> Error.
  static bool bundled(const std::string& path);
  /// Every parameter (for checkpointing), names prefixed "aux.lm", "aux.mapper", ...
  models::ParamList<float> params();
};

/// Writes `model` and `heads` as ONE model file: models::ClaspModel::load reads it as the plain
/// model (it ignores the heads' "aux.*" tensors and the meta key "aux"), Heads::load reads the
/// heads from it. The heads must match the model (vocabulary, embedding width).
void save_bundle(const models::ClaspModel& model, const Heads& heads, const std::string& path);

}  // namespace clasp::heads
