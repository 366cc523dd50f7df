// slice3d with pre-integrated transfer functions (--preintegrated): exact on
// a homogeneous box, and on real CT with narrow opacity peaks 0.5 slices per
// voxel reach the accuracy post-classification needs 2 slices per voxel for.
#include <gtest/gtest.h>

#include "lamina/reference/reference.h"
#include "render/render_test_support.h"
#include "support/test_support.h"
#include "lamina/volume/phantoms.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

TEST(Preintegrated, HomogeneousBoxIsExact) {
  PhantomParams pp;
  pp.dims = {30, 44, 25};
  pp.spacing = {1.0, 0.7, 1.6};
  const Volume volume = make_constant_box(pp, 1.0f);
  const glm::dvec3 rgb(0.9, 0.55, 0.2);
  const TransferFunction tf = test::constant_tf(rgb, 0.03, 1.0);
  for (bool perspective : {false, true}) {
    CameraParams cp;
    cp.azimuth = 30;
    cp.elevation = 20;
    cp.perspective = perspective;
    cp.width = 96;
    cp.height = 80;
    const Camera camera = make_volume_camera(volume, cp);
    RenderParams params;
    params.preintegrated = true;
    const Image image = test::render_gl(test::shared_context(Backend::egl), volume, tf, camera, params);
    const ErrorMetrics e = compare_images(image, test::analytic_box_image(volume, camera, rgb, 0.03, 1.0));
    std::cout << "pre-integrated box" << (perspective ? " (perspective)" : "") << ": RMSE " << e.rmse << ", max "
              << e.max_abs << "\n";
    EXPECT_LE(e.rmse, 1e-3);
  }
}

// Three narrow opacity peaks on the engine (8-bit): a thin shell at each of
// three densities, which point samples step over when they are far apart.
TransferFunction peaks_tf() {
  TransferFunction tf;
  tf.name = "peaks";
  tf.colors = {ColorPoint{0, {0.2, 0.4, 1.0}}, ColorPoint{100, {0.2, 0.4, 1.0}}, ColorPoint{150, {1.0, 0.8, 0.2}},
               ColorPoint{200, {1.0, 0.3, 0.2}}, ColorPoint{255, {1.0, 0.3, 0.2}}};
  tf.opacities = {OpacityPoint{0, 0.0},    OpacityPoint{95, 0.0},  OpacityPoint{100, 0.4}, OpacityPoint{105, 0.0},
                  OpacityPoint{155, 0.0},  OpacityPoint{158, 0.6}, OpacityPoint{161, 0.0}, OpacityPoint{215, 0.0},
                  OpacityPoint{218, 0.9},  OpacityPoint{221, 0.0}, OpacityPoint{255, 0.0}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

TEST(Preintegrated, HalfASlicePerVoxelMatchesPostClassificationAtTwo) {
  const std::string path = test::data_file("ct_engine_256x256x128_u8.vti");
  const Volume volume = read_volume(path);
  const TransferFunction tf = peaks_tf();
  CameraParams cp;
  cp.azimuth = -35;
  cp.elevation = 25;
  cp.width = cp.height = 128;
  const Camera camera = make_volume_camera(volume, cp);
  const Image reference = render_reference(volume, tf, camera);
  auto renderer = make_renderer(RenderMode::slice3d, test::shared_context(Backend::egl));
  renderer->set_volume(volume);
  renderer->set_transfer_function(tf);
  auto rmse = [&](double per_voxel, bool preintegrated) {
    RenderParams params;
    params.sample_distance = 1.0 / per_voxel;
    params.preintegrated = preintegrated;
    renderer->draw(camera, params);
    const Image image = renderer->read_image();
    const ErrorMetrics e = compare_images(image, reference);
    std::cout << (preintegrated ? "pre-integrated" : "post-classified") << " at " << per_voxel
              << " slices/voxel: RMSE " << e.rmse << ", p99 " << e.p99 << ", max " << e.max_abs << "\n";
    write_png(test::scratch_dir(std::string("peaks-") + (preintegrated ? "pre-" : "post-") + std::to_string(per_voxel)) +
                  "/slice3d.png", image, glm::vec3(0.0f));
    return e.rmse;
  };
  write_png(test::scratch_dir("peaks-reference") + "/reference.png", reference, glm::vec3(0.0f));
  const double post_half = rmse(0.5, false), post_two = rmse(2.0, false);
  const double pre_half = rmse(0.5, true), pre_two = rmse(2.0, true);
  EXPECT_GT(covered_fraction(reference), 0.2);
  EXPECT_LE(pre_half, post_two) << "the target: pre-integration at 0.5 slices per voxel";
  EXPECT_LT(pre_half, 0.5 * post_half) << "pre-integration should beat post-classification at the same distance";
  EXPECT_LT(pre_two, pre_half);
}

}  // namespace
}  // namespace lamina
