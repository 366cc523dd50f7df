// The table corrected for one stretch (transfer/opacity_correction.h): at the
// transfer table's entries it is exactly (c alpha, alpha) of a constant
// stretch; between them it follows the table's own interpolation of colour
// and extinction, to the bound the header states.
#include <gtest/gtest.h>

#include <cmath>

#include "lamina/transfer/opacity_correction.h"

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

constexpr double kLength = 0.05;

// The largest opacity error, over the table's whole range, of `read` (the
// opacity a reader of `corrected` finds at fractional corrected entry v)
// against the table's own value.
template <class Read>
double worst_read_error(const TransferTable& table, const CorrectedTable& corrected, Read read) {
  double worst = 0;
  for (int i = 0; i <= 3000; ++i) {
    const double u = 3.0 * i / 3000;  // in transfer-table entries
    worst = std::max(worst, std::abs(read(corrected, u * corrected.refine) - exact_at(table, u, kLength).w));
  }
  return worst;
}

CorrectedTable refined_table(const TransferTable& table, int refine) {
  CorrectedTableParams params;
  params.length = kLength;
  params.refine = refine;
  return make_corrected_table(table, params);
}

TEST(OpacityCorrection, LinearReadsBetweenEntriesStayWithinTheStatedBound) {
  const TransferTable table = steep_table();
  const auto linear = [](const CorrectedTable& corrected, double v) {
    const int e = std::min(int(v), corrected.size() - 2);
    const double f = v - e;
    return corrected.entries[size_t(e)].w * (1 - f) + corrected.entries[size_t(e + 1)].w * f;
  };
  for (int refine : {1, 4, 16}) {
    const CorrectedTable corrected = refined_table(table, refine);
    ASSERT_EQ(corrected.refine, refine);
    // dtau = 40 between entries 1 and 2: (dtau L / refine)^2 / 8.
    const double bound = std::pow(40.0 * kLength / refine, 2) / 8;
    const double worst = worst_read_error(table, corrected, linear);
    EXPECT_LE(worst, bound) << "refine " << refine;
    EXPECT_GT(worst, bound / 20) << "refine " << refine << ": the bound is far from the error it bounds";
  }
}

// slice3d reads a table of 16 or more entries per step without filtering:
// the nearest entry is half a refined step away at most, so its opacity is
// off by at most that times the steepest slope of the table's opacity.
TEST(OpacityCorrection, NearestReadsStayWithinHalfARefinedStep) {
  const TransferTable table = steep_table();
  // GL_NEAREST at coordinate (v + 0.5) / size: entry floor(v + 0.5).
  const auto nearest = [](const CorrectedTable& corrected, double v) {
    return double(corrected.entries[size_t(std::min(int(std::floor(v + 0.5)), corrected.size() - 1))].w);
  };
  for (int refine : {4, 16, 32}) {
    const CorrectedTable corrected = refined_table(table, refine);
    // The opacity is steepest between entries 2 and 3 (dtau = -41.5), at tau = 0.5:
    // |d alpha / du| = 41.5 L exp(-0.5 L).
    const double bound = 41.5 * kLength * std::exp(-0.5 * kLength) * 0.5 / refine;
    const double worst = worst_read_error(table, corrected, nearest);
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
