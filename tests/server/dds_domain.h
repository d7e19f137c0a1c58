// A DDS domain id of the test run's own (1..230), so concurrent test runs on one machine never see
// each other's daemons: $CLASP_TEST_DDS_DOMAIN if set, else derived from the pid and clock.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>

namespace clasp::testing {

inline int unique_domain(int offset = 0) {
  if (const char* env = std::getenv("CLASP_TEST_DDS_DOMAIN")) return 1 + (std::atoi(env) - 1 + offset) % 230;
  static const int base = [] {
    const auto t = std::chrono::steady_clock::now().time_since_epoch().count();
    return static_cast<int>((static_cast<unsigned long long>(::getpid()) * 7919ull + static_cast<unsigned long long>(t)) % 230);
  }();
  return 1 + (base + offset) % 230;
}

}  // namespace clasp::testing
