// The VolPack peer draws the scene lamina's reference does: the same view,
// size, transfer function and opacity correction (its error is VolPack's
// pre-classified shear-warp, not a misplaced camera or a missed correction).
#include <gtest/gtest.h>

#include "lamina/bench/bench.h"
#include "lamina/reference/reference.h"
#include "support/test_support.h"
#include "lamina/volume/readers.h"

namespace lamina::bench {
namespace {

TEST(VolpackPeer, DrawsTheReferenceScene) {
  const Volume volume = read_volume(test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd"));
  const TransferFunction tf = resolve_transfer_function("", volume);
  for (auto [azimuth, elevation] : {std::pair{0.0, 0.0}, {30.0, 20.0}, {45.0, 0.0}}) {
    const Camera camera = make_volume_camera(volume, {.azimuth = azimuth, .elevation = elevation, .width = 128, .height = 128});
    if (auto why = volpack_unavailable(volume, camera)) GTEST_SKIP() << *why;
    const VolpackFrame frame = render_volpack(volume, tf, camera, 1);
    const ErrorMetrics e = compare_images(frame.image, render_reference(volume, tf, camera));
    // Measured: 0.050-0.061 (VolPack's pre-classified, voxel-resolution image); a
    // misplaced, mirrored or uncorrected scene is beyond 0.08.
    EXPECT_LT(e.rmse, 0.08) << azimuth;
    EXPECT_GT(frame.classify_ms, 0);
  }
}

}  // namespace
}  // namespace lamina::bench
