// common/progress: off a terminal the bar prints one plain line per 10% of progress and a final
// "took" line, clamps progress to the total and never divides by a zero total.
#include "common/progress.h"

#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace clasp {
namespace {

// Everything written to the (non-terminal) temporary file, split into lines.
std::vector<std::string> lines_of(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::vector<std::string> out;
  std::string line;
  for (int c; (c = std::fgetc(f)) != EOF;) {
    if (c == '\n') {
      out.push_back(line);
      line.clear();
    } else {
      line.push_back(static_cast<char>(c));
    }
  }
  if (!line.empty()) out.push_back(line);
  return out;
}

TEST(ProgressBar, PlainOutputPrintsOnceEveryTenPercent) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressBar bar("gen", 100, f);
    for (uint64_t i = 1; i <= 25; ++i) bar.update(i, "loss 0.5");
  }
  const auto lines = lines_of(f);
  ASSERT_EQ(lines.size(), 2u);  // 10% and 20%
  EXPECT_EQ(lines[0].rfind("gen [##..........................] 10/100 ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find(" eta "), std::string::npos);
  EXPECT_EQ(lines[0].substr(lines[0].size() - 8), "loss 0.5");
  EXPECT_EQ(lines[1].rfind("gen [#####.......................] 20/100 ", 0), 0u) << lines[1];
  EXPECT_EQ(lines[0].find('\r'), std::string::npos);  // no terminal control codes in logs
  std::fclose(f);
}

TEST(ProgressBar, FinishDrawsTheFullBarAndKeepsTheLastStatus) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressBar bar("train", 3, f);
  bar.update(1, "epoch 1");
  bar.finish();
  const auto lines = lines_of(f);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].rfind("train [#########...................] 1/3 ", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("train [############################] 3/3 ", 0), 0u) << lines[1];
  EXPECT_NE(lines[1].find(" took "), std::string::npos);
  EXPECT_EQ(lines[1].substr(lines[1].size() - 7), "epoch 1");
  EXPECT_GE(bar.elapsed_seconds(), 0.0);
  std::fclose(f);
}

TEST(ProgressBar, ClampsOverrunAndTreatsZeroTotalAsOne) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressBar over("x", 4, f);
  over.update(40);
  ProgressBar zero("z", 0, f);
  zero.finish("done");
  const auto lines = lines_of(f);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[0].find("] 4/4 "), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("] 1/1 "), std::string::npos) << lines[1];
  EXPECT_EQ(lines[1].substr(lines[1].size() - 4), "done");
  std::fclose(f);
}

}  // namespace
}  // namespace clasp
