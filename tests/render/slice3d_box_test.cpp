// slice3d against the exact image of a homogeneous box (anisotropic spacing,
// non-cubic dims): RMSE <= 1e-3 at 2 slices per voxel in every view.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/trigonometric.hpp>

#include "render/render_test_support.h"
#include "lamina/render/slice3d/renderer.h"
#include "support/test_support.h"
#include "lamina/volume/phantoms.h"

namespace lamina {
namespace {

struct View {
  const char* name;
  double azimuth;
  double elevation;
  bool perspective;
  double zoom;
};

// Azimuth and elevation that put the eye on the +diagonal of the box, looking down it.
View diagonal_view(const glm::dvec3& extent) {
  const glm::dvec3 to_eye = glm::normalize(extent);
  return {"diagonal", glm::degrees(std::atan2(to_eye.x, to_eye.z)), glm::degrees(std::asin(to_eye.y)), false, 1};
}

class BoxTest : public ::testing::TestWithParam<View> {};

const glm::dvec3 kColor(0.9, 0.55, 0.2);
constexpr double kAlpha = 0.03;
constexpr double kUnitDistance = 1.0;

Volume analytic_box() {
  PhantomParams params;
  params.dims = {30, 44, 25};
  params.spacing = {1.0, 0.7, 1.6};   // box 30 x 30.8 x 40
  return make_constant_box(params, 1.0f);
}

TEST_P(BoxTest, MatchesTheExactChordOpacity) {
  const View view = GetParam();
  const Volume volume = analytic_box();
  CameraParams cp;
  cp.azimuth = view.azimuth;
  cp.elevation = view.elevation;
  cp.perspective = view.perspective;
  cp.zoom = view.zoom;
  cp.width = 96;
  cp.height = 80;
  const Camera camera = make_volume_camera(volume, cp);
  const TransferFunction tf = test::constant_tf(kColor, kAlpha, kUnitDistance);
  FrameStats stats;
  const Image image = test::render_gl(test::shared_context(Backend::egl), volume, tf, camera, {}, &stats);
  const Image expected = test::analytic_box_image(volume, camera, kColor, kAlpha, kUnitDistance);
  const ErrorMetrics e = compare_images(image, expected);
  std::cout << "box " << view.name << ": RMSE " << e.rmse << ", p99 " << e.p99 << ", max " << e.max_abs << ", "
            << stats.slices << " slices, d " << stats.sample_distance << ", covered "
            << covered_fraction(expected) << "\n";
  const std::string dir = test::scratch_dir(std::string("box-") + view.name);
  write_png(dir + "/slice3d.png", image, glm::vec3(0.0f));
  write_png(dir + "/exact.png", expected, glm::vec3(0.0f));
  EXPECT_FALSE(has_non_finite(image));
  EXPECT_GT(covered_fraction(expected), 0.2);
  EXPECT_LE(e.rmse, 1e-3);
  EXPECT_DOUBLE_EQ(stats.sample_distance, 0.35);   // 2 slices per voxel: the smallest spacing / 2
  // Early termination draws the planes front to back: in one draw where a fragment reads its pixel, else in
  // batches with a marking pass between them.
  const int64_t batches = (stats.slices + Slice3dOptions{}.termination_interval - 1) / Slice3dOptions{}.termination_interval;
  const bool fetch = test::shared_context(Backend::egl).capabilities().framebuffer_fetch;
  EXPECT_EQ(stats.draw_calls, fetch ? 1 : 2 * batches - 1);
}

INSTANTIATE_TEST_SUITE_P(Views, BoxTest,
                         ::testing::Values(View{"front", 0, 0, false, 1}, View{"side", 90, 0, false, 1},
                                           View{"top", 0, 90, false, 1}, View{"back", 180, 0, false, 1.3},
                                           View{"oblique", 30, 20, false, 1}, View{"oblique2", -125, -40, false, 1.2},
                                           diagonal_view(glm::dvec3(30, 30.8, 40)),
                                           View{"perspective", 30, 20, true, 1},
                                           View{"perspective_close", -60, 35, true, 2.5},
                                           View{"inside", 20, 10, true, 10}),
                         [](const auto& info) { return std::string(info.param.name); });

// With perspective the rays cross the planes obliquely; without the per-fragment
// d / cos(theta) the image corners would be too transparent. A wide view
// (camera close, most rays far off the axis) shows the correction matters.
TEST(Box, PerspectiveOffAxisRaysAreCorrected) {
  const Volume volume = analytic_box();
  CameraParams cp;
  cp.azimuth = 0;
  cp.perspective = true;
  cp.zoom = 6;  // eye inside the box, 15 degrees off axis at the image edge
  cp.width = cp.height = 64;
  const Camera camera = make_volume_camera(volume, cp);
  const TransferFunction tf = test::constant_tf(kColor, kAlpha, kUnitDistance);
  const Image image = test::render_gl(test::shared_context(Backend::egl), volume, tf, camera);
  const Image expected = test::analytic_box_image(volume, camera, kColor, kAlpha, kUnitDistance);
  // The corner pixel's ray is the most oblique: its opacity must match there too.
  for (auto [x, y] : {std::pair{0, 0}, std::pair{63, 0}, std::pair{0, 63}, std::pair{63, 63}, std::pair{32, 32}})
    EXPECT_NEAR(image.at(x, y).w, expected.at(x, y).w, 2e-4) << x << "," << y;
}

// A plane count that does not divide the box still composites exactly:
// the first and last slab of each ray reach to where it enters and leaves,
// so every ray that crosses a plane (its chord is longer than d) is exact up
// to rasterisation snapping vertices to a fraction of a pixel (a ray grazing
// a polygon's edge moves by that much into or out of its slab).
TEST(Box, AnySliceCountKeepsTheChordExact) {
  const Volume volume = analytic_box();
  CameraParams cp;
  cp.azimuth = 40;
  cp.elevation = -25;
  cp.width = cp.height = 64;
  const Camera camera = make_volume_camera(volume, cp);
  const Camera local = camera_in_volume_frame(camera, volume);
  const TransferFunction tf = test::constant_tf(kColor, 0.2, kUnitDistance);
  const Image expected = test::analytic_box_image(volume, camera, kColor, 0.2, kUnitDistance);
  for (int64_t slices : {7, 30, 101, 250}) {
    RenderParams params;
    params.slices = slices;
    FrameStats stats;
    const Image image = test::render_gl(test::shared_context(Backend::egl), volume, tf, camera, params, &stats);
    EXPECT_LE(stats.slices, slices);
    EXPECT_GE(stats.slices, slices - 1);
    double worst = 0;
    int long_rays = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const auto hit = intersect_ray_box(camera_ray(local, x + 0.5, y + 0.5), volume.local_box());
        if (!hit || hit->t_exit - hit->t_enter < 1.01 * stats.sample_distance) continue;
        ++long_rays;
        worst = std::max(worst, double(std::abs(image.at(x, y).w - expected.at(x, y).w)));
      }
    std::cout << "box at " << slices << " slices (" << stats.slices << " drawn): RMSE "
              << compare_images(image, expected).rmse << ", max alpha error over " << long_rays
              << " rays longer than d: " << worst << "\n";
    EXPECT_GT(long_rays, 1000);
    EXPECT_LE(worst, 2e-3) << slices;
  }
}

}  // namespace
}  // namespace lamina
