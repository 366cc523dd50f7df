// slice3d's one texture laid out along the view (Slice3dOptions::
// view_aligned_texture, render/volume_texture.h TexelAxes): the axes follow
// the rays' leading axis, and any order samples the image of the volume's
// own order in every texel format, compositing mode and view.
#include <gtest/gtest.h>

#include <iostream>

#include "render/render_test_support.h"
#include "lamina/render/slice3d/renderer.h"
#include "lamina/render/volume_texture.h"

namespace lamina {
namespace {

TEST(TexelAxes, TheRaysLeadingAxisRunsAlongTheTexelRows) {
  EXPECT_EQ(view_aligned_axes({1.0, 0.0, 0.0}), TexelAxes(0, 1, 2));
  EXPECT_EQ(view_aligned_axes({0.2, -0.9, 0.3}), TexelAxes(1, 0, 2));
  EXPECT_EQ(view_aligned_axes({0.47, 0.34, -0.81}), TexelAxes(2, 0, 1));
  // A current order stays while its x axis is within 10% of the leading one.
  EXPECT_EQ(view_aligned_axes({0.75, 0.1, 0.70}, {2, 0, 1}), TexelAxes(2, 0, 1));
  EXPECT_EQ(view_aligned_axes({0.80, 0.1, 0.70}, {2, 0, 1}), TexelAxes(0, 1, 2));
  EXPECT_EQ(view_aligned_axes({0.0, 0.0, 0.0}), kVolumeOrder);
}

Volume phantom(VoxelType type) { return test::quantised_phantom({41, 34, 27}, type); }

// Never opaque enough for early termination, so the images differ only by rounding.
TransferFunction translucent_tf(const Volume& volume) { return test::translucent_band_tf(volume, 0.1, 0.2); }

struct AxesView {
  const char* name;
  double azimuth, elevation;
  bool perspective;
  TexelAxes axes;  // what a software rasteriser lays the texture out in
};

// Rays led by z, x and y (SPEC 4: azimuth 0 looks down -z, 90 down -x).
constexpr AxesView kViews[] = {{"z-led", 20, 15, false, {2, 0, 1}},
                               {"x-led", 75, -20, false, {0, 1, 2}},
                               {"y-led", 30, 70, false, {1, 0, 2}},
                               {"z-led perspective", -25, 10, true, {2, 0, 1}}};

TEST(Slice3dTexelAxes, AnyOrderSamplesTheImageOfTheVolumesOrder) {
  Context& context = test::shared_context(Backend::egl);
  const bool software = context.capabilities().software_rasteriser;
  for (const VoxelType type : {VoxelType::u8, VoxelType::u16, VoxelType::f32}) {
    const Volume volume = phantom(type);
    const TransferFunction tf = translucent_tf(volume);
    for (const TexelFormat format : {TexelFormat::native, TexelFormat::r16, TexelFormat::float32}) {
      if (type != VoxelType::u8 && format == TexelFormat::r16) continue;  // the same as native
      if (type == VoxelType::f32 && format == TexelFormat::native) continue;
      // R8 (8-bit weights, rounded between the filter's lerps) keeps the volume's order.
      const TexelStorage storage = format == TexelFormat::float32 ? TexelStorage::r32f
                                   : format == TexelFormat::r16   ? TexelStorage::r16
                                                                  : TexelStorage::native;
      const bool aligns = software && volume_texel_format(volume, storage).internal_format != GL_R8;
      Slice3dRenderer volume_order(context, {.texel_format = format, .view_aligned_texture = false});
      Slice3dRenderer aligned(context, {.texel_format = format});
      for (Slice3dRenderer* r : {&volume_order, &aligned}) {
        r->set_volume(volume);
        r->set_transfer_function(tf);
      }
      for (const AxesView& view : kViews)
        for (const test::CompositingMode& mode : test::kCompositingModes) {
          const Camera camera = test::view_camera(volume, view.azimuth, view.elevation, 64, view.perspective);
          RenderParams params;
          mode.apply(params);
          volume_order.draw(camera, params);
          aligned.draw(camera, params);
          EXPECT_EQ(volume_order.texel_axes(), kVolumeOrder);
          EXPECT_EQ(aligned.texel_axes(), aligns ? view.axes : kVolumeOrder) << view.name;
          const ErrorMetrics e = compare_images(aligned.read_image(), volume_order.read_image());
          const std::string what = std::string(to_string(type)) +
                                   (format == TexelFormat::float32 ? " as floats, "
                                    : format == TexelFormat::r16   ? " as R16, "
                                                                   : ", ") +
                                   view.name + ", " +
                                   mode.name;
          std::cout << what << ": max " << e.max_abs << "\n";
          // The filter's lerps run along other axes first: float rounding,
          // which the corrected table (a sample by its nearest entry) and
          // shading's gradients (differences of samples) magnify; measured
          // up to 1.6e-5.
          EXPECT_LE(e.max_abs, mode.shading ? 2e-4 : 5e-5) << what;
        }
    }
  }
}

// Turning the view lays the texture out again, and a progressive upload
// fills the laid-out texture: each frame is a fresh renderer's.
TEST(Slice3dTexelAxes, TurningTheViewLaysTheTextureOutAgain) {
  Context& context = test::shared_context(Backend::egl);
  if (!context.capabilities().software_rasteriser) GTEST_SKIP() << "the texture keeps the volume's order on a GPU";
  const Volume volume = phantom(VoxelType::u16);
  const TransferFunction tf = translucent_tf(volume);
  Slice3dRenderer turning(context);
  turning.set_volume(volume);
  turning.set_transfer_function(tf);
  for (const AxesView& view : {kViews[0], kViews[1], kViews[2], kViews[0]}) {
    const Camera camera = test::view_camera(volume, view.azimuth, view.elevation, 64, view.perspective);
    while (turning.upload_step(camera, {}, 0.0) < 1.0) {
    }
    EXPECT_EQ(turning.texel_axes(), view.axes) << view.name;
    turning.draw(camera, {});
    Slice3dRenderer fresh(context);
    fresh.set_volume(volume);
    fresh.set_transfer_function(tf);
    fresh.draw(camera, {});
    EXPECT_EQ(fresh.texel_axes(), view.axes) << view.name;
    EXPECT_LE(compare_images(turning.read_image(), fresh.read_image()).max_abs, 1e-7) << view.name;
  }
}

}  // namespace
}  // namespace lamina
