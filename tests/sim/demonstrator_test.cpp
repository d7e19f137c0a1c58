#include "sim/demonstrator.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>

#include "sim/generate.h"
#include "sim/world.h"

namespace clasp::sim {
namespace {

// Per-family success of the scripted oracle over 500 seeded train episodes (100 per family, 200
// steps each, LT's eval horizon). The floor, 80% per family, is the "large majority" the issue
// asks for, set below every measured rate (docs/simulator.md) so that a regression in physics,
// tasks or oracle geometry shows up while seed-to-seed noise (+-4% at n = 100) does not.
TEST(Demonstrator, SuccessRatePerFamilyAboveFloor) {
  GenerateConfig cfg;
  cfg.episodes = 500;
  cfg.seed = 1234;
  cfg.threads = 2;
  const Dataset d = generate_dataset(cfg, make_true_state_features);
  std::array<int, kNumTaskFamilies> ok{}, n{};
  for (const auto& e : d.episodes) {
    ok[static_cast<int>(e.label.family)] += e.success;
    n[static_cast<int>(e.label.family)] += 1;
  }
  for (int f = 0; f < kNumTaskFamilies; ++f) {
    const double rate = double(ok[f]) / n[f];
    std::printf("%-30s %3d / %3d = %.3f\n", std::string(family_name(static_cast<TaskFamily>(f))).c_str(),
                ok[f], n[f], rate);
    EXPECT_GE(rate, 0.80) << family_name(static_cast<TaskFamily>(f));
  }
}

TEST(Demonstrator, ActionsRespectTheOracleSpeedCap) {
  GenerateConfig cfg;
  cfg.episodes = 10;
  cfg.seed = 7;
  const Dataset d = generate_dataset(cfg, make_true_state_features);
  for (const auto& e : d.episodes) {
    ASSERT_GT(e.num_steps(), 0);
    for (const auto& a : e.actions) EXPECT_LE(std::hypot(a.x, a.y), kOracleMaxStep + 1e-9);
  }
}

}  // namespace
}  // namespace clasp::sim
