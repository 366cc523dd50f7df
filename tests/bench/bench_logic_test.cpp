// The harness's bookkeeping, on hand-made points: rounds merged into one
// point, the target check's verdict, the displayed-image error and the
// --modes parser. (The sweep itself needs GL and minutes: `lamina bench --quick`.)
#include <gtest/gtest.h>

#include "lamina/bench/bench.h"
#include "lamina/common/error.h"

namespace lamina::bench {
namespace {

BenchPoint point(const std::string& mode, double spv, double median_ms, double displayed_rmse,
                 const std::string& dataset = "engine", BenchView view = {30, 20}) {
  BenchPoint p;
  p.mode = mode;
  p.dataset = dataset;
  p.view = view;
  p.samples_per_voxel = spv;
  p.ms = {median_ms, median_ms * 0.9, median_ms * 1.2};
  p.frames = 3;
  p.displayed.rmse = displayed_rmse;
  return p;
}

TEST(MergeRounds, OnePointPerSettingWithTheMedianOfTheRoundsMedians) {
  std::vector<BenchPoint> rounds = {point("slice3d", 1, 10, 0.01), point("slice3d", 2, 20, 0.005),
                                    point("slice3d", 1, 30, 0.01),  point("slice3d", 2, 21, 0.005),
                                    point("slice3d", 1, 11, 0.01),  point("slice3d", 1, 12, 0.01, "head")};
  const std::vector<BenchPoint> merged = merge_rounds(rounds);
  ASSERT_EQ(merged.size(), 3u);
  EXPECT_EQ(merged[0].ms.median, 11);        // median of 10, 30, 11
  EXPECT_DOUBLE_EQ(merged[0].ms.min, 9);     // the smallest minimum (10 * 0.9)
  EXPECT_DOUBLE_EQ(merged[0].ms.max, 36);    // the largest maximum (30 * 1.2)
  EXPECT_EQ(merged[0].frames, 9);
  EXPECT_EQ(merged[1].ms.median, 20.5);      // two rounds: the mean of the middle two
  EXPECT_EQ(merged[2].dataset, "head");
  EXPECT_EQ(merged[2].ms.median, 12);
  // Merging merged points again changes nothing.
  const std::vector<BenchPoint> again = merge_rounds(merged);
  ASSERT_EQ(again.size(), merged.size());
  for (size_t i = 0; i < again.size(); ++i) EXPECT_EQ(again[i].ms.median, merged[i].ms.median);
}

TEST(MergeRounds, ViewsAreDifferentSettings) {
  const auto merged = merge_rounds({point("splat", 1, 5, 0.1, "engine", {0, 0}), point("splat", 1, 7, 0.1, "engine", {30, 20})});
  EXPECT_EQ(merged.size(), 2u);
}

TEST(CheckTarget, APeerPointIsBeatenByALaminaPointAsAccurateInHalfTheTime) {
  const std::vector<BenchPoint> points = {
      point("slice3d", 1, 10, 0.010), point("slice3d", 2, 18, 0.004),
      point("vtk-gpu", 1, 40, 0.012),         // beaten by spv 1 (10 <= 20, 0.010 <= 0.012)
      point("vtk-fixedpoint", 2, 30, 0.005),  // 0.004 <= 0.005 but 18 > 15: not beaten
  };
  const std::vector<TargetCheck> checks = check_target(points);
  ASSERT_EQ(checks.size(), 1u);
  const TargetCheck& c = checks[0];
  EXPECT_EQ(c.peer_points, 2);
  EXPECT_EQ(c.peer_points_beaten, 1);
  ASSERT_EQ(c.unbeaten.size(), 1u);
  EXPECT_NE(c.unbeaten[0].find("vtk-fixedpoint"), std::string::npos);
  EXPECT_EQ(c.best_peer_rmse, 0.005);
  EXPECT_EQ(c.best_peer_ms, 30);
  EXPECT_EQ(c.lamina_ms_at_best, 18);
  EXPECT_NEAR(c.speedup_at_best(), 30.0 / 18.0, 1e-12);
  EXPECT_FALSE(c.passed());
}

TEST(CheckTarget, PassesOnlyWhenEveryPeerPointIsBeatenAndThreeTimesFasterAtItsBest) {
  std::vector<BenchPoint> points = {point("slice3d", 1, 5, 0.004), point("vtk-gpu", 1, 16, 0.005),
                                    point("vtk-gpu", 2, 40, 0.0045)};
  std::vector<TargetCheck> checks = check_target(points);
  ASSERT_EQ(checks.size(), 1u);
  EXPECT_TRUE(checks[0].all_beaten());
  EXPECT_EQ(checks[0].speedup_at_best(), 8);
  EXPECT_TRUE(checks[0].passed());
  points[0].ms.median = 14;  // more than half of 16 ms: the first peer point is no longer beaten
  checks = check_target(points);
  EXPECT_FALSE(checks[0].all_beaten());
  EXPECT_FALSE(checks[0].passed());
  // A scene without peers has no check; one lamina point less accurate than every peer has no speed-up.
  EXPECT_TRUE(check_target({point("slice3d", 1, 5, 0.004)}).empty());
  checks = check_target({point("slice3d", 1, 1, 0.02), point("vtk-gpu", 1, 40, 0.01)});
  EXPECT_EQ(checks[0].lamina_ms_at_best, 0);
  EXPECT_EQ(checks[0].speedup_at_best(), 0);
}

EfficiencyPoint efficiency_point(double default_ms, double unskipped_ms, const std::string& dataset = "engine") {
  EfficiencyPoint e;
  e.dataset = dataset;
  e.view = {30, 20};
  e.default_ms = default_ms;
  e.unskipped_ms = unskipped_ms;
  e.default_samples = 3'000'000;
  e.unskipped_samples = 30'000'000;
  return e;
}

// At every VTK point: shear-warp's fastest point as accurate against slice3d's.
TEST(ShearWarpAgainstSlice3d, SaysAtEveryVtkPointWhetherShearWarpIsNoSlower) {
  const std::vector<BenchPoint> points = {
      point("slice3d", 1, 20, 0.010),    point("slice3d", 2, 40, 0.004),
      point("shear-warp", 0.5, 8, 0.011), point("shear-warp", 1, 15, 0.009), point("shear-warp", 2, 50, 0.003),
      point("vtk-gpu", 1, 30, 0.012),     // slice3d 20 ms, shear-warp 15 ms: no slower
      point("vtk-fixedpoint", 2, 60, 0.005),  // slice3d 40 ms, shear-warp 50 ms: slower by 1.25x
      point("vtk-gpu", 4, 90, 0.0035),    // slice3d none, shear-warp 50 ms
      point("volpack", 1, 5, 0.02),       // not a VTK point
  };
  const std::vector<SliceCheck> checks = check_shear_warp_against_slice3d(points);
  ASSERT_EQ(checks.size(), 3u);
  EXPECT_EQ(checks[0].slice3d_ms, 20);
  EXPECT_EQ(checks[0].shear_warp_ms, 8);
  EXPECT_TRUE(checks[0].no_slower());
  EXPECT_EQ(checks[1].slice3d_ms, 40);
  EXPECT_EQ(checks[1].shear_warp_ms, 50);
  EXPECT_FALSE(checks[1].no_slower());
  EXPECT_EQ(checks[2].slice3d_ms, 0);
  EXPECT_TRUE(checks[2].no_slower());
  const std::string table = slice_check_markdown(checks);
  EXPECT_NE(table.find("SLOWER by 1.25x"), std::string::npos) << table;
  // Without both modes in the scene there is nothing to compare.
  EXPECT_TRUE(check_shear_warp_against_slice3d({point("slice3d", 1, 20, 0.01), point("vtk-gpu", 1, 30, 0.012)}).empty());
}

TEST(CheckVolpack, ReportsTheFastestShearWarpPointAsAccurateWithItsCpuTime) {
  std::vector<BenchPoint> points = {point("volpack", 1, 10, 0.02), point("shear-warp", 0.25, 6, 0.019),
                                    point("shear-warp", 0.5, 9, 0.01), point("shear-warp", 0.15, 3, 0.03)};
  points[0].cpu_ms = 8;
  points[1].cpu_ms = 4;
  const std::vector<VolpackCheck> checks = check_volpack(points);
  ASSERT_EQ(checks.size(), 1u);
  EXPECT_EQ(checks[0].shear_warp_ms, 6);
  EXPECT_EQ(checks[0].shear_warp_spv, 0.25);
  EXPECT_NEAR(checks[0].speedup(), 10.0 / 6.0, 1e-12);
  EXPECT_NEAR(checks[0].cpu_speedup(), 2.0, 1e-12);
  EXPECT_FALSE(checks[0].passed());
}

TEST(MergeRounds, CpuTimeIsTheMedianOfTheRounds) {
  std::vector<BenchPoint> rounds = {point("shear-warp", 1, 10, 0.01), point("shear-warp", 1, 12, 0.01),
                                    point("shear-warp", 1, 11, 0.01)};
  rounds[0].cpu_ms = 5;
  rounds[1].cpu_ms = 9;
  rounds[2].cpu_ms = 6;
  EXPECT_EQ(merge_rounds(rounds)[0].cpu_ms, 6);
}

TEST(SampleEfficiency, IsTheDefaultRateOverTheRateWithoutSkippingWithATargetOf75Percent) {
  // 3 M samples in 40 ms against 30 M in 300 ms: 75 against 100 per ms.
  EXPECT_NEAR(efficiency_point(40, 300).efficiency(), 0.75, 1e-12);
  EXPECT_TRUE(efficiency_point(40, 300).passed());
  EXPECT_FALSE(efficiency_point(41, 300).passed());
  EXPECT_EQ(efficiency_point(40, 0).efficiency(), 0);
  const std::string table = efficiency_markdown({efficiency_point(40, 300), efficiency_point(80, 300, "head")});
  EXPECT_NE(table.find("| engine | az30_el20 | 40.0 | 3.00 M | 75.0 | 300.0 | 30.00 M | 100.0 | 75.0% | PASS |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("| head | az30_el20 | 80.0 |"), std::string::npos);
  EXPECT_NE(table.find("37.5% | FAIL |"), std::string::npos) << table;
}

TEST(SampleEfficiency, RoundsMergeIntoTheMedianOfTheirTimesPerDataset) {
  const std::vector<EfficiencyPoint> merged = merge_efficiency_rounds(
      {efficiency_point(40, 300), efficiency_point(90, 200, "head"), efficiency_point(60, 500),
       efficiency_point(50, 400)});
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged[0].dataset, "engine");
  EXPECT_EQ(merged[0].default_ms, 50);
  EXPECT_EQ(merged[0].unskipped_ms, 400);
  EXPECT_EQ(merged[1].default_ms, 90);
}

TEST(DisplayedError, QuantisesTheTestImageOverTheBackground) {
  Image image(2, 1), reference(2, 1);
  image.pixels = {glm::vec4(0.5f, 0.25f, 0.0f, 0.5f), glm::vec4(0.0f)};
  reference.pixels = image.pixels;
  // Over white the first pixel shows (1, 0.75, 0.5); in 8 bits 0.5 becomes 128/255, the largest error.
  const ErrorMetrics e = displayed_error(image, reference, glm::dvec3(1.0));
  EXPECT_NEAR(e.max_abs, 128.0 / 255.0 - 0.5, 1e-7);
  // Values on the 8-bit grid survive the quantisation exactly.
  Image on_grid(1, 1, glm::vec4(51 / 255.0f, 102 / 255.0f, 1.0f, 1.0f));
  EXPECT_EQ(displayed_error(on_grid, on_grid, glm::dvec3(0.0)).max_abs, 0);
}

TEST(ModeSpec, ParsesModesAndThePreintegratedOption) {
  EXPECT_EQ(parse_mode_spec("slice2d").mode, RenderMode::slice2d);
  const ModeSpec p = parse_mode_spec("slice3d+preintegrated");
  EXPECT_EQ(p.mode, RenderMode::slice3d);
  EXPECT_TRUE(p.preintegrated);
  EXPECT_EQ(p.name, "slice3d+preintegrated");
  EXPECT_THROW(parse_mode_spec("reference"), Error);
  EXPECT_THROW(parse_mode_spec("slice3d+fast"), Error);
  EXPECT_THROW(parse_mode_spec("raycast"), Error);
  EXPECT_EQ(view_label({30, -20}), "az30_el-20");
}

}  // namespace
}  // namespace lamina::bench
