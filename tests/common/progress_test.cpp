// ProgressCounter: reports from many threads arrive in order, 0 first, 1 last and once.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "lamina/common/parallel.h"
#include "lamina/common/progress.h"

namespace lamina {
namespace {

TEST(ProgressCounter, ReportsIncreasingFractionsEndingAtOneFromAnyThread) {
  std::vector<double> seen;
  const ProgressFn fn = [&](std::string_view phase, double fraction) {
    EXPECT_EQ(phase, "layers");
    seen.push_back(fraction);  // the counter serialises its calls
  };
  ProgressCounter counter(fn, "layers", 10000);
  counter.start();
  parallel_for(0, 10000, [&](int64_t) { counter.add(1); }, 4);
  ASSERT_EQ(seen.size(), size_t(ProgressCounter::kSteps) + 1);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GT(seen[i], seen[i - 1]);
}

TEST(ProgressCounter, FewUnitsStillEndAtOneAndNoFunctionIsFine) {
  std::vector<double> seen;
  const ProgressFn fn = [&](std::string_view, double fraction) { seen.push_back(fraction); };
  ProgressCounter counter(fn, "bytes", 3);
  counter.start();
  counter.add(2);
  counter.add(5);  // more than the total: capped
  EXPECT_EQ(seen, (std::vector<double>{0.0, 0.665, 1.0}));
  const ProgressFn none;
  ProgressCounter quiet(none, "bytes", 3);
  quiet.start();
  quiet.add(3);
}

}  // namespace
}  // namespace lamina
