#include "common/json_config.h"

#include <algorithm>

namespace clasp::json_config {

void only_keys(const nlohmann::json& j, std::string_view what, std::string_view section,
               const std::vector<std::string_view>& allowed) {
  CLASP_CHECK(j.is_object(), what, ": '", section, "' must be a JSON object");
  for (const auto& [k, v] : j.items())
    CLASP_CHECK(std::find(allowed.begin(), allowed.end(), k) != allowed.end(), what, ": unknown key '", k,
                "' in '", section, "'");
}

}  // namespace clasp::json_config
