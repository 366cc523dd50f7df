#include "lamina/common/timing.h"

#include <gtest/gtest.h>

namespace lamina {
namespace {

TEST(Timing, MedianMinMax) {
  const TimeSummary odd = summarize_times({5, 1, 9});
  EXPECT_EQ(odd.median, 5);
  EXPECT_EQ(odd.min, 1);
  EXPECT_EQ(odd.max, 9);
  EXPECT_EQ(median({4, 1, 3, 2}), 2.5);
  EXPECT_EQ(median({7}), 7);
  const TimeSummary none = summarize_times({});
  EXPECT_EQ(none.median, 0);
  EXPECT_EQ(none.max, 0);
}

}  // namespace
}  // namespace lamina
