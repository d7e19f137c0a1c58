#include "common/text.h"

#include <cctype>

namespace clasp {

std::string normalise_text(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  bool space = true;  // drops leading separators
  for (char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (std::isalnum(c)) {
      out.push_back(static_cast<char>(std::tolower(c)));
      space = false;
    } else if (!space) {
      out.push_back(' ');
      space = true;
    }
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

}  // namespace clasp
