// Named tensors + a JSON metadata string in one versioned file (common/binary_io: magic
// "CLASPMDL", version, CRC-32C, atomic write). One file holds a whole model: the config, the
// tokenizer vocabulary and normalisation go in `meta`, every Parameter (and optionally its AdamW
// moments, for resuming) goes in `tensors` under its dotted name.
//
// Payload (version 1): string meta_json; u64 count; count x { string name; i32 rows; i32 cols;
// float[rows*cols] data (u64-counted, aligned) }.
#pragma once

#include <string>
#include <vector>

#include "models/core/parameter.h"

namespace clasp::models {

inline constexpr char kCheckpointMagic[] = "CLASPMDL";
inline constexpr uint32_t kCheckpointVersion = 1;

struct NamedTensor {
  std::string name;
  int rows = 0, cols = 0;
  std::vector<float> data;  // rows * cols, row-major
};

class Checkpoint {
 public:
  std::string meta_json;  // free-form JSON (config, vocabulary, training state)
  std::vector<NamedTensor> tensors;

  /// Writes the file atomically. Throws clasp::Error on I/O failure.
  void save(const std::string& path) const;
  /// Reads and verifies a file: wrong magic/version, truncation, checksum, absurd shapes or
  /// duplicate names -> clasp::Error naming the file and the fault.
  static Checkpoint load(const std::string& path);

  void add(const std::string& name, const MatF& value);
  bool has(const std::string& name) const;
  /// The tensor `name`; missing -> clasp::Error (kCorrupt).
  const NamedTensor& get(const std::string& name) const;

  /// Stores every parameter value (and, with `moments`, its AdamW m and v as "<name>@m/@v").
  void add_params(const ParamList<float>& params, bool moments);
  /// Loads every parameter by name; missing tensor or shape mismatch -> clasp::Error. With
  /// `moments`, also restores m/v when present.
  void load_params(const ParamList<float>& params, bool moments) const;
};

}  // namespace clasp::models
