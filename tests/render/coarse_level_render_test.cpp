// The coarse level drawn as the viewer draws it (render/coarse_render.h):
// close to the fine image of a smooth phantom, and far from it when placed
// half a coarse voxel off or drawn with the coarse volume's own opacity unit
// distance; and slice3d's stepwise upload (upload_step) makes progress every
// step and leaves draw() nothing to upload.
#include <gtest/gtest.h>

#include <cmath>

#include "lamina/paging/coarse_level.h"
#include "lamina/render/coarse_render.h"
#include "render/render_test_support.h"
#include "lamina/render/slice3d/renderer.h"
#include "lamina/volume/phantoms.h"

namespace lamina {
namespace {

TransferFunction ramp_tf() {
  TransferFunction tf;
  tf.name = "ramp";
  tf.colors = {ColorPoint{0.0, {0.1, 0.2, 0.9}}, ColorPoint{0.5, {0.9, 0.5, 0.2}}, ColorPoint{1.0, {1.0, 1.0, 0.9}}};
  tf.opacities = {OpacityPoint{0.0, 0.0}, OpacityPoint{0.15, 0.0}, OpacityPoint{1.0, 0.5}};
  return tf;  // opacity unit distance: the volume's (its smallest spacing)
}

struct View {
  double azimuth, elevation;
  bool perspective;
};
constexpr View kViews[] = {{30, 20, false}, {-70, 40, true}};

TEST(CoarseLevelRender, IsABlurredCopyOfTheFineImage) {
  Context& context = test::shared_context(Backend::egl);
  PhantomParams pp;
  pp.dims = {90, 77, 64};  // 77 divides by neither 2 nor 4
  pp.spacing = {1.0, 1.1, 1.3};
  const Volume fine = make_gaussian_blob(pp, 0.2);
  const TransferFunction tf = ramp_tf();
  for (int factor : {2, 4}) {
    CoarseLevelParams cp;
    cp.factor = factor;
    const Volume coarse = make_coarse_level(fine, cp);
    Volume shifted = coarse;  // half a coarse voxel along x: the misplacement the test must catch
    shifted.origin.x += 0.5 * coarse.spacing.x;
    for (const View& v : kViews) {
      const Camera camera = test::view_camera(fine, v.azimuth, v.elevation, 96, v.perspective);
      const Image a = test::render_gl(context, fine, tf, camera);
      const Image b = test::render_gl(context, coarse, coarse_transfer_function(tf, fine), camera);
      const Image off = test::render_gl(context, shifted, coarse_transfer_function(tf, fine), camera);
      const Image own = test::render_gl(context, coarse, tf, camera);
      const double rmse = compare_images(b, a).rmse, rmse_off = compare_images(off, a).rmse,
                   rmse_own = compare_images(own, a).rmse;
      std::cout << "factor " << factor << " view " << v.azimuth << ": RMSE " << rmse << ", half a voxel off "
                << rmse_off << ", own unit distance " << rmse_own << "\n";
      // Measured: 2.4e-4 and 2.8e-4 at 2x, 8.8e-4 and 1.4e-3 at 4x. The box
      // filter changes a smooth field by O(h^2 f''), a misplacement by O(h f'):
      // half a coarse voxel off costs 0.011-0.014 (2x) and 0.020-0.027 (4x),
      // the coarse volume's own unit distance 0.034-0.070, both above twice the bound.
      const double bound = factor == 2 ? 0.001 : 0.003;
      EXPECT_LE(rmse, bound);
      EXPECT_GE(rmse_off, 2 * bound);
      EXPECT_GE(rmse_own, 2 * bound);
    }
  }
}

TEST(UploadStep, PagesArriveOneAStepAtLeastAndDrawThenUploadsNothing) {
  Context& context = test::shared_context(Backend::egl);
  PhantomParams pp;
  pp.dims = {45, 38, 29};
  const Volume volume = make_marschner_lobb(pp);
  Slice3dOptions paged;
  paged.paging = Paging::always;
  paged.page_size = 16;
  const TransferFunction tf = ramp_tf();
  const Camera camera = test::view_camera(volume, 30, 20, 64);
  Slice3dRenderer stepped(context, paged), direct(context, paged);
  for (Slice3dRenderer* r : {&stepped, &direct}) {
    r->set_volume(volume);
    r->set_transfer_function(tf);
  }
  std::vector<double> fractions;
  for (int step = 0; step < 100 && (fractions.empty() || fractions.back() < 1); ++step)
    fractions.push_back(stepped.upload_step(camera, {}, 0.0));
  ASSERT_EQ(fractions.back(), 1.0);
  ASSERT_GE(fractions.size(), 3u);
  for (size_t i = 1; i < fractions.size(); ++i) EXPECT_GT(fractions[i], fractions[i - 1]);
  const FrameStats s = stepped.draw(camera, {});
  const FrameStats d = direct.draw(camera, {});
  EXPECT_EQ(s.pages_uploaded, 0);
  EXPECT_EQ(int64_t(fractions.size()), d.pages_uploaded);  // one page a step at a budget of 0
  EXPECT_LE(compare_images(stepped.read_image(), direct.read_image()).max_abs, 1e-6);
}

TEST(UploadStep, TheOneTextureFillsAChunkOfLayersAStep) {
  Context& context = test::shared_context(Backend::egl);
  // 2 MiB layers of u16: 8 layers a chunk, so 12 layers take two steps.
  Volume volume;
  volume.dims = {1024, 1024, 12};
  volume.type = VoxelType::u16;
  volume.source = "ramp";
  volume.voxels.resize(size_t(volume.voxel_count()) * 2);
  for (int64_t n = 0; n < volume.voxel_count(); ++n) {
    const uint16_t v = uint16_t((n * 37) % 65536);
    std::memcpy(&volume.voxels[size_t(n) * 2], &v, 2);
  }
  update_stored_range(volume);
  ASSERT_EQ(upload_chunk_layers(volume), 8);
  TransferFunction tf = ramp_tf();
  tf.colors = {ColorPoint{0, {1, 0, 0}}, ColorPoint{65535, {0, 1, 1}}};
  tf.opacities = {OpacityPoint{0, 0.0}, OpacityPoint{65535, 0.02}};
  const Camera camera = test::view_camera(volume, 10, 60, 48);
  Slice3dRenderer stepped(context), direct(context);
  for (Slice3dRenderer* r : {&stepped, &direct}) {
    r->set_volume(volume);
    r->set_transfer_function(tf);
  }
  EXPECT_DOUBLE_EQ(stepped.upload_step(camera, {}, 0.0), 8.0 / 12.0);
  EXPECT_EQ(stepped.upload_step(camera, {}, 0.0), 1.0);
  stepped.draw(camera, {});
  direct.draw(camera, {});
  EXPECT_FALSE(stepped.paged());
  EXPECT_EQ(compare_images(stepped.read_image(), direct.read_image()).max_abs, 0.0);
}

}  // namespace
}  // namespace lamina
