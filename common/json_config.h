// Strict reading of JSON configuration files. A config is checked section by section: a key the
// section does not know, or a value of the wrong type, is refused with an error naming the file
// kind, the section and the key, so a typo never silently falls back to a default.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/error.h"

namespace clasp::json_config {

/// The JSON document in file `path`; `what` names the file kind in errors: kNotFound "cannot open
/// WHAT 'PATH'" when it cannot be read, kInvalidArgument "WHAT 'PATH' is not valid JSON: ..." when
/// it does not parse.
nlohmann::json load_file(const std::string& path, std::string_view what);

/// Throws kInvalidArgument unless `j` is an object whose keys are all in `allowed`;
/// `what` names the file kind ("config", "aux config", ...), `section` the object checked.
void only_keys(const nlohmann::json& j, std::string_view what, std::string_view section,
               const std::vector<std::string_view>& allowed);

/// Reads j[key] into `out` when the key is present (absent: `out` keeps its default);
/// a value of the wrong type throws kInvalidArgument naming `what` and the key.
template <typename T>
void read(const nlohmann::json& j, std::string_view what, std::string_view key, T& out) {
  const auto it = j.find(std::string(key));
  if (it == j.end()) return;
  try {
    out = it->template get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCode::kInvalidArgument, detail::concat(what, ": bad value for '", key, "': ", e.what()));
  }
}

}  // namespace clasp::json_config
