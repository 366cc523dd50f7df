// The table corrected for one stretch (transfer/opacity_correction.h): at the
// transfer table's entries it is exactly (c alpha, alpha) of a constant
// stretch; between them it follows the table's own interpolation of colour
// and extinction, to the bound the header states.
#include <gtest/gtest.h>

#include <cmath>

#include "transfer/opacity_correction.h"

namespace lamina {
namespace {

TransferTable steep_table() {
  TransferTable table;
  table.range = {10.0, 20.0};
  // Extinction jumps by 40 per world unit between entries 1 and 2.
  table.entries = {{1.0f, 0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f, 2.0f}, {0.0f, 0.0f, 1.0f, 42.0f}, {1.0f, 1.0f, 1.0f, 0.5f}};
  return table;
}

// The table's own value at fractional entry u: colour and extinction
// interpolated linearly, then the stretch L's opacity.
glm::dvec4 exact_at(const TransferTable& table, double u, double length) {
  const int e = std::min(int(u), table.size() - 2);
  const double f = u - e;
  const glm::dvec4 entry = glm::dvec4(table.entries[size_t(e)]) * (1 - f) + glm::dvec4(table.entries[size_t(e + 1)]) * f;
  const double alpha = -std::expm1(-entry.w * length);
  return {glm::dvec3(entry) * alpha, alpha};
}

TEST(OpacityCorrection, EntriesArePremultipliedOpacitiesOfTheStretch) {
  const TransferTable table = steep_table();
  CorrectedTableParams params;
  params.length = 0.05;
  params.refine = 8;
  const CorrectedTable corrected = make_corrected_table(table, params);
  ASSERT_EQ(corrected.size(), 3 * 8 + 1);
  EXPECT_EQ(corrected.range.min, 10.0);
  EXPECT_EQ(corrected.range.max, 20.0);
  for (int e = 0; e < corrected.size(); ++e) {
    const glm::dvec4 want = exact_at(table, e / 8.0, params.length);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(corrected.entries[size_t(e)][c], want[c], 1e-6) << "entry " << e;
  }
  // At the table's entries the opacity is exactly 1 - exp(-tau L).
  EXPECT_NEAR(corrected.entries[16].w, 1.0 - std::exp(-42.0 * 0.05), 1e-7);
  EXPECT_NEAR(corrected.entries[8].y, 1.0 - std::exp(-2.0 * 0.05), 1e-7);
}

TEST(OpacityCorrection, LinearReadsBetweenEntriesStayWithinTheStatedBound) {
  const TransferTable table = steep_table();
  for (int refine : {1, 4, 16}) {
    CorrectedTableParams params;
    params.length = 0.05;
    params.refine = refine;
    const CorrectedTable corrected = make_corrected_table(table, params);
    // dtau = 40 between entries 1 and 2: (dtau L / refine)^2 / 8.
    const double bound = std::pow(40.0 * 0.05 / refine, 2) / 8;
    double worst = 0;
    for (int i = 0; i <= 3000; ++i) {
      const double u = 3.0 * i / 3000;  // in transfer-table entries
      const double v = u * refine;      // in corrected entries
      const int e = std::min(int(v), corrected.size() - 2);
      const double f = v - e;
      const double read = corrected.entries[size_t(e)].w * (1 - f) + corrected.entries[size_t(e + 1)].w * f;
      worst = std::max(worst, std::abs(read - exact_at(table, u, params.length).w));
    }
    EXPECT_LE(worst, bound) << "refine " << refine;
    EXPECT_GT(worst, bound / 20) << "refine " << refine << ": the bound is far from the error it bounds";
  }
}

// slice3d reads a table of 16 or more entries per step without filtering:
// the nearest entry is half a refined step away at most, so its opacity is
// off by at most that times the steepest slope of the table's opacity.
TEST(OpacityCorrection, NearestReadsStayWithinHalfARefinedStep) {
  const TransferTable table = steep_table();
  for (int refine : {4, 16, 32}) {
    CorrectedTableParams params;
    params.length = 0.05;
    params.refine = refine;
    const CorrectedTable corrected = make_corrected_table(table, params);
    // The opacity is steepest between entries 2 and 3 (dtau = -41.5), at tau = 0.5:
    // |d alpha / du| = 41.5 L exp(-0.5 L).
    const double slope = 41.5 * 0.05 * std::exp(-0.5 * 0.05);
    const double bound = slope * 0.5 / refine;
    double worst = 0;
    for (int i = 0; i <= 3000; ++i) {
      const double u = 3.0 * i / 3000;  // in transfer-table entries
      // GL_NEAREST at coordinate (v + 0.5) / size: entry floor(v + 0.5).
      const int e = std::min(int(std::floor(u * refine + 0.5)), corrected.size() - 1);
      worst = std::max(worst, std::abs(corrected.entries[size_t(e)].w - exact_at(table, u, params.length).w));
    }
    EXPECT_LE(worst, bound) << "refine " << refine;
    EXPECT_GT(worst, bound / 4) << "refine " << refine << ": the bound is far from the error it bounds";
  }
}

TEST(OpacityCorrection, RefinementShrinksToTheSizeLimit) {
  TransferTable table;
  table.range = {0.0, 1.0};
  table.entries.assign(1001, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
  CorrectedTableParams params;
  params.refine = 8;
  params.max_size = 4096;
  EXPECT_EQ(make_corrected_table(table, params).size(), 4001);
  EXPECT_EQ(make_corrected_table(table, params).refine, 4);
  table.entries.resize(1);
  EXPECT_EQ(make_corrected_table(table, params).size(), 1);
}

}  // namespace
}  // namespace lamina
