// 4,000 random slice3d frames (16x16) of small anisotropic phantoms, from
// outside, on the surface and inside the box, orthographic and perspective,
// at 0.25 to 4 samples per voxel: no NaN or Inf, alpha within [0, 1], and
// every 10th frame (at 8 samples per voxel) within a measured error of the
// reference renderer.
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "lamina/reference/reference.h"
#include "lamina/render/renderer.h"
#include "stress/stress_support.h"

namespace lamina {
namespace {

constexpr int kVolumes = 16;
constexpr int kFramesPerVolume = 250;

// Cool-to-warm with a transparent floor, over the phantoms' range [0, 1].
TransferFunction phantom_tf() {
  TransferFunction tf;
  tf.name = "stress";
  tf.colors = {ColorPoint{0.0, {0.23, 0.30, 0.75}}, ColorPoint{0.5, {0.87, 0.87, 0.87}},
               ColorPoint{1.0, {0.71, 0.02, 0.15}}};
  tf.opacities = {OpacityPoint{0.0, 0.0}, OpacityPoint{0.2, 0.0}, OpacityPoint{0.6, 0.3}, OpacityPoint{1.0, 0.8}};
  return tf;
}

// The compared frames use 8 samples per voxel: these volumes are 5..17 voxels
// wide, so the thin shell and the Marschner-Lobb rings change within a voxel
// and at 2 per voxel the sampling error alone reaches RMSE 0.039 (shell, from
// inside) and max abs 0.23 (Marschner-Lobb); at 4 per voxel 0.0066, at 8 per
// voxel RMSE 0.0048 and max abs 0.099 (one grazing pixel; measured over the
// 400 frames). The bounds give about 2x headroom over the 8-per-voxel figures.
constexpr double kComparedSamplesPerVoxel = 8;
constexpr double kMaxRmse = 0.01;
constexpr double kMaxAbs = 0.2;

TEST(RenderStress, RandomViewsAreFiniteAndNearTheReference) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const char* phantoms[] = {"blob", "shell", "marschner-lobb"};
  const TransferFunction tf = phantom_tf();
  double worst_rmse = 0, worst_max = 0, sum_rmse = 0;
  int compared = 0, frames = 0, inside = 0;
  for (int v = 0; v < kVolumes; ++v) {
    const Volume volume = test::random_small_volume(rng, phantoms[v % 3]);
    auto renderer = make_renderer(RenderMode::slice3d, test::stress_context());
    renderer->set_volume(volume);
    renderer->set_transfer_function(tf);
    for (int f = 0; f < kFramesPerVolume; ++f, ++frames) {
      const test::RandomView rv = test::random_view(volume, rng, 16, 16);
      const Camera camera = make_volume_camera(volume, rv.params);
      const bool compare = frames % 10 == 0;
      const double spv = compare ? kComparedSamplesPerVoxel : std::pow(2.0, -2 + 4 * unit(rng));   // 0.25 .. 4
      RenderParams params;
      params.sample_distance = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z}) / spv;
      renderer->draw(camera, params);
      const Image image = renderer->read_image();
      inside += rv.place == test::EyePlace::inside;
      SCOPED_TRACE("volume " + std::to_string(v) + " frame " + std::to_string(f) + ": az " +
                   std::to_string(rv.params.azimuth) + " el " + std::to_string(rv.params.elevation) + " zoom " +
                   std::to_string(rv.params.zoom) + (rv.params.perspective ? " perspective" : " orthographic"));
      ASSERT_FALSE(has_non_finite(image));
      for (const glm::vec4& p : image.pixels) {
        ASSERT_GE(p.w, 0.0f);
        ASSERT_LE(p.w, 1.0f + 1e-6f);
        ASSERT_LE(std::max({p.x, p.y, p.z}), p.w + 1e-5f);   // premultiplied: colour <= alpha (colours <= 1)
      }
      if (!compare) continue;
      const ErrorMetrics e = compare_images(image, render_reference(volume, tf, camera));
      ++compared;
      sum_rmse += e.rmse;
      worst_rmse = std::max(worst_rmse, e.rmse);
      worst_max = std::max(worst_max, e.max_abs);
      EXPECT_LE(e.rmse, kMaxRmse);
      EXPECT_LE(e.max_abs, kMaxAbs);
    }
  }
  std::cout << frames << " frames (" << inside << " from inside the box), " << compared
            << " against the reference: mean RMSE " << sum_rmse / compared << ", worst RMSE " << worst_rmse
            << ", worst max abs " << worst_max << "\n";
  EXPECT_EQ(compared, kVolumes * kFramesPerVolume / 10);
}

}  // namespace
}  // namespace lamina
