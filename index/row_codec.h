// Storage precisions of the flat index's row matrices (means and sigmas). A row of padded_dim
// elements (a multiple of 16, zero-padded) is stored as
//   fp32   4 bytes per element, as given
//   fp16   2 bytes per element, IEEE binary16, round to nearest even (about 3.3 significant digits)
//   int8   1 byte per element plus one float per row: symmetric per-row scale s = max|x| / 127 and
//          codes round(x / s) in [-127, 127], so x ~= s * code. A per-row scale needs no training and
//          never clips an item added later, unlike per-dimension ranges fitted on a first batch.
// Inner products against a coded row are exact dots against the decoded row: the kernels decode
// on the fly and an int8 row's dot is multiplied by its scale. Per-item constants (the CSD/W2 bias,
// 1/|mu|) are computed from the float input, so the only error is the dot's quantisation error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace clasp::index {

enum class Storage : uint8_t { kF32 = 0, kF16 = 1, kI8 = 2 };

/// "fp32", "fp16", "int8".
const char* storage_name(Storage s);
/// Parses a storage name; throws kInvalidArgument naming it otherwise.
Storage parse_storage(std::string_view name);
/// Bytes per stored element: 4, 2, 1.
size_t code_bytes(Storage s);

/// Throws kInvalidArgument (naming the item and the field) if storage s cannot represent x:
/// fp16 holds magnitudes up to 65504 (larger values would become infinities and poison scores).
void check_encodable(Storage s, std::span<const float> x, const char* field, uint64_t id);

/// Encodes one row of padded_dim floats (a multiple of 16) into codes (padded_dim * code_bytes
/// bytes); returns the row's scale (int8; 1 otherwise).
float encode_row(Storage s, const float* x, size_t padded_dim, uint8_t* codes);

/// Decodes n rows, `row_bytes` apart, into floats `out_stride` apart (scales: int8 per-row
/// scales, ignored otherwise).
void decode_rows(Storage s, const uint8_t* codes, size_t row_bytes, const float* scales, size_t n,
                 size_t padded_dim, float* out, size_t out_stride);

/// Scalar IEEE binary16 conversions (round to nearest even; inf/NaN kept), the portable path and
/// the reference the vector path is tested against.
uint16_t half_from_float(float f);
float float_from_half(uint16_t h);

}  // namespace clasp::index
