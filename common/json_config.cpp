#include "common/json_config.h"

#include <algorithm>
#include <fstream>

namespace clasp::json_config {

nlohmann::json load_file(const std::string& path, std::string_view what) {
  std::ifstream in(path);
  CLASP_CHECK_CODE(in.good(), ErrorCode::kNotFound, "cannot open ", what, " '", path, "'");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCode::kInvalidArgument, detail::concat(what, " '", path, "' is not valid JSON: ", e.what()));
  }
}

void only_keys(const nlohmann::json& j, std::string_view what, std::string_view section,
               const std::vector<std::string_view>& allowed) {
  CLASP_CHECK(j.is_object(), what, ": '", section, "' must be a JSON object");
  for (const auto& [k, v] : j.items())
    CLASP_CHECK(std::find(allowed.begin(), allowed.end(), k) != allowed.end(), what, ": unknown key '", k,
                "' in '", section, "'");
}

}  // namespace clasp::json_config
