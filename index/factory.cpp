#include "index/factory.h"

#include <charconv>
#include <string>
#include <vector>

#include "common/error.h"
#include "index/flat_index.h"

namespace clasp::index {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  for (size_t i = 0; i <= s.size(); ++i)
    if (i == s.size() || s[i] == ',') {
      parts.push_back(trim(s.substr(start, i - start)));
      start = i + 1;
    }
  return parts;
}

int parse_int(std::string_view text, std::string_view whole, const char* what, int lo, int hi) {
  int v = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  CLASP_CHECK(ec == std::errc() && p == text.data() + text.size() && v >= lo && v <= hi, "index description '",
              whole, "': ", what, " must be an integer in ", lo, "..", hi, ", got '", text, "'");
  return v;
}

}  // namespace

Storage parse_flat_storage(std::string_view description) {
  const auto parts = split(description);
  CLASP_CHECK(!parts.empty() && parts[0] == "Flat", "index description '", description,
              "' is not a Flat description");
  CLASP_CHECK(parts.size() <= 2, "index description '", description, "': Flat takes one option (fp32, fp16, int8)");
  if (parts.size() == 1) return Storage::kF32;
  for (Storage s : {Storage::kF32, Storage::kF16, Storage::kI8})
    if (parts[1] == storage_name(s)) return s;
  CLASP_CHECK(false, "index description '", description, "': unknown Flat storage '", parts[1],
              "' (known: fp32, fp16, int8)");
  return Storage::kF32;
}

HnswParams parse_hnsw_description(std::string_view description) {
  const auto parts = split(description);
  CLASP_CHECK(!parts.empty() && parts[0].rfind("HNSW", 0) == 0, "index description '", description,
              "' is not an HNSW description");
  HnswParams p;
  p.M = parse_int(parts[0].substr(4), description, "M (as in HNSW32)", 2, 256);
  for (size_t i = 1; i < parts.size(); ++i) {
    const std::string_view part = parts[i];
    const size_t eq = part.find('=');
    CLASP_CHECK(eq != std::string_view::npos, "index description '", description, "': expected key=value, got '",
                part, "'");
    const std::string_view key = trim(part.substr(0, eq)), value = trim(part.substr(eq + 1));
    if (key == "ef") {
      p.ef_search = parse_int(value, description, "ef", 1, 1 << 20);
    } else if (key == "efC") {
      p.ef_construction = parse_int(value, description, "efC", 1, 1 << 16);
    } else {
      CLASP_CHECK(false, "index description '", description, "': unknown HNSW option '", key,
                  "' (known: ef, efC)");
    }
  }
  return p;
}

std::unique_ptr<Index> make_index(std::string_view description, size_t dim) {
  const std::string_view d = trim(description);
  if (d == "Flat" || d.rfind("Flat,", 0) == 0) return std::make_unique<FlatIndex>(dim, parse_flat_storage(d));
  if (d.rfind("HNSW", 0) == 0) return std::make_unique<HnswIndex>(dim, parse_hnsw_description(d));
  CLASP_CHECK(false, "unknown index description '", description,
              "' (known: Flat[,fp16|,int8], HNSW<M>[,ef=<n>][,efC=<n>], e.g. HNSW32,ef=128)");
  return nullptr;
}

}  // namespace clasp::index
