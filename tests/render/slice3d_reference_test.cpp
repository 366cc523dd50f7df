// slice3d against the CPU reference renderer on real CT (data/) and
// on a phantom seen from inside: RMSE <= 2e-3 at 2 slices per voxel, and
// falling as the slice count grows.
#include <gtest/gtest.h>

#include "lamina/reference/reference.h"
#include "render/render_test_support.h"
#include "support/test_support.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/phantoms.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

struct Case {
  const char* name;
  const char* file;
  const char* preset;     // a preset, or "engine" for engine_tf()
  double azimuth;
  double elevation;
  int size;
  double rmse_at_2;       // bound at 2 slices per voxel; 0: only the trend is asserted
};

class CtTest : public ::testing::TestWithParam<Case> {};

// RMSE against the reference at 0.5, 1, 2, 4 and 8 slices per voxel.
TEST_P(CtTest, ConvergesToTheReference) {
  const Case c = GetParam();
  const std::string path = test::data_file(c.file);
  const Volume volume = read_volume(path);
  const TransferFunction tf = std::string(c.preset) == "engine" ? test::engine_tf() : *make_preset(c.preset, volume);
  CameraParams cp;
  cp.azimuth = c.azimuth;
  cp.elevation = c.elevation;
  cp.width = cp.height = c.size;
  const Camera camera = make_volume_camera(volume, cp);
  Context& context = test::shared_context(Backend::egl);
  const Image reference = render_reference(volume, tf, camera);
  auto renderer = make_renderer(RenderMode::slice3d, context);
  renderer->set_volume(volume);
  renderer->set_transfer_function(tf);
  const double smallest = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
  const std::string dir = test::scratch_dir(std::string("ct-") + c.name);
  write_png(dir + "/reference.png", reference, glm::vec3(0.0f));
  std::vector<double> rmse;
  for (double per_voxel : {0.5, 1.0, 2.0, 4.0, 8.0}) {
    RenderParams params;
    params.sample_distance = per_voxel == 2.0 ? 0.0 : smallest / per_voxel;   // 2 per voxel is the default
    const FrameStats stats = renderer->draw(camera, params);
    const Image image = renderer->read_image();
    const ErrorMetrics e = compare_images(image, reference);
    std::cout << c.name << " at " << per_voxel << " slices/voxel (" << stats.slices << " slices): RMSE " << e.rmse
              << ", p99 " << e.p99 << ", max " << e.max_abs << "\n";
    write_png(dir + "/slice3d_" + std::to_string(per_voxel) + ".png", image, glm::vec3(0.0f));
    rmse.push_back(e.rmse);
    if (per_voxel == 2.0) {
      if (c.rmse_at_2 > 0) {
        EXPECT_LE(e.rmse, c.rmse_at_2) << "at 2 slices per voxel";
      }
      EXPECT_DOUBLE_EQ(stats.sample_distance, smallest / 2);
    }
  }
  EXPECT_GT(covered_fraction(reference), 0.2) << "the view shows too little to test";
  for (size_t i = 1; i < rmse.size(); ++i) EXPECT_LT(rmse[i], rmse[i - 1]) << "RMSE did not fall at step " << i;
}

INSTANTIATE_TEST_SUITE_P(Shared, CtTest,
                         ::testing::Values(Case{"head", "ct_head_vtk_headsq_64x64x93_i16.nrrd", "ct-skin-bone", 30, 15, 96, 2e-3},
                                           Case{"head_side", "ct_head_vtk_headsq_64x64x93_i16.nrrd", "ct-skin-bone", 90, -20, 96, 2e-3},
                                           Case{"engine", "ct_engine_256x256x128_u8.vti", "engine", -35, 25, 128, 2e-3},
                                           // Opaque bone on 8-bit data: its 0 -> 0.6 ramp spans 8 stored
                                           // values, a surface post-classification at 2 slices per
                                           // voxel cannot resolve; only the convergence is asserted.
                                           Case{"engine_bone", "ct_engine_256x256x128_u8.vti", "ct-bone", -35, 25, 96, 0}),
                         [](const auto& info) { return std::string(info.param.name); });

// A camera inside the volume, close to a structure: the nearest planes are
// dropped at the near plane and the first one drawn integrates from the eye.
TEST(Inside, MatchesTheReferenceFromWithinTheVolume) {
  PhantomParams pp;
  pp.dims = {48, 40, 56};
  pp.spacing = {1.0, 1.25, 0.9};
  const Volume volume = make_marschner_lobb(pp);
  const TransferFunction tf = test::phantom_band_tf(0.15, 0.3);
  for (double zoom : {8.0, 14.0}) {
    CameraParams cp;
    cp.azimuth = 25;
    cp.elevation = 10;
    cp.perspective = true;
    cp.zoom = zoom;
    cp.width = cp.height = 80;
    const Camera camera = make_volume_camera(volume, cp);
    ASSERT_TRUE(volume.local_box().contains(camera_in_volume_frame(camera, volume).eye)) << "eye not inside";
    const Image reference = render_reference(volume, tf, camera);
    const Image image = test::render_gl(test::shared_context(Backend::egl), volume, tf, camera);
    const ErrorMetrics e = compare_images(image, reference);
    std::cout << "inside at zoom " << zoom << ": RMSE " << e.rmse << ", max " << e.max_abs << ", covered "
              << covered_fraction(reference) << "\n";
    const std::string dir = test::scratch_dir("inside-" + std::to_string(int(zoom)));
    write_png(dir + "/slice3d.png", image, glm::vec3(0.0f));
    write_png(dir + "/reference.png", reference, glm::vec3(0.0f));
    EXPECT_GT(covered_fraction(reference), 0.9);
    EXPECT_LE(e.rmse, 2e-3);
  }
}

}  // namespace
}  // namespace lamina
