// slice3d paging: a paged volume renders the image of the one-texture path
// in every mode and view, through a pool of any size, and a volume past the
// GL 3D-texture limit renders in slice3d and matches the reference; and the
// texel formats (TexelFormat) of one texture against its pages.
#include <gtest/gtest.h>

#include <cmath>

#include "render/render_test_support.h"
#include "lamina/common/cpu.h"
#include "lamina/reference/reference.h"
#include "lamina/render/slice3d/renderer.h"
#include "lamina/volume/phantoms.h"

namespace lamina {
namespace {

// The Marschner-Lobb phantom stored as u8 (or u16), on dims no page size used divides.
Volume u8_phantom(const glm::ivec3& dims, VoxelType type = VoxelType::u8) { return test::quantised_phantom(dims, type); }

struct View {
  const char* name;
  double azimuth, elevation;
  bool perspective;
  double zoom;
};

// R8 textures, which a paged 8-bit volume always takes (TexelFormat).
TEST(Paging, PagedAndOneTextureGiveTheSameImageInEveryModeAndView) {
  Context& context = test::shared_context(Backend::egl);
  const Volume volume = u8_phantom({45, 38, 29});
  const TransferFunction tf = test::translucent_tf(100);
  const Slice3dOptions single{.texel_format = TexelFormat::native};
  Slice3dOptions paged = single;
  paged.paging = Paging::always;
  paged.page_size = 16;  // 3 x 3 x 2 pages, the last ones partial
  Slice3dOptions four = paged;
  four.max_pages = 4;
  Slice3dRenderer one(context, single), all(context, paged), small(context, four);
  for (Slice3dRenderer* r : {&one, &all, &small}) {
    r->set_volume(volume);
    r->set_transfer_function(tf);
  }
  const View views[] = {{"axis", 0, 0, false, 1},       {"oblique", 30, 20, false, 1},
                        {"diagonal", 45, 35.26, false, 1}, {"perspective", -60, 25, true, 1.5},
                        {"inside", 20, 10, true, 6}};
  double worst = 0;
  for (const View& view : views)
    for (const test::CompositingMode& mode : test::kCompositingModes) {
      const Camera camera = test::view_camera(volume, view.azimuth, view.elevation, 56, view.perspective, view.zoom);
      RenderParams params;
      mode.apply(params);
      params.slices = 0;
      one.draw(camera, params);
      const Image reference = one.read_image();
      const FrameStats all_stats = all.draw(camera, params);
      const Image unlimited = all.read_image();
      const FrameStats small_stats = small.draw(camera, params);
      const Image streamed = small.read_image();
      EXPECT_FALSE(one.paged());
      EXPECT_TRUE(all.paged());
      EXPECT_EQ(all_stats.page_runs, 1) << view.name << " " << mode.name;
      EXPECT_LE(small_stats.pages_resident, 4);
      float peak = 0;
      for (const glm::vec4& p : reference.pixels) peak = std::max(peak, p.w);
      if (!mode.mip) {
        EXPECT_LT(peak, 1.0 - 1.0 / 4096) << "the premise: no pixel is terminated";
      }
      EXPECT_GT(covered_fraction(reference), 0.1) << view.name;
      const double a = compare_images(unlimited, reference).max_abs;
      const double b = compare_images(streamed, unlimited).max_abs;
      std::cout << view.name << " " << mode.name << ": paged vs one texture max " << a << ", pool of 4 ("
                << small_stats.page_runs << " runs, " << small_stats.pages_uploaded << " uploads) vs unlimited max "
                << b << "\n";
      EXPECT_LE(a, 1e-6) << view.name << " " << mode.name;
      EXPECT_LE(b, 1e-6) << view.name << " " << mode.name;
      worst = std::max({worst, a, b});
    }
  std::cout << "largest difference: " << worst << "\n";
}

TEST(Paging, ResidentPagesStayAcrossFramesAndEmptyPagesAreNeverUploaded) {
  Context& context = test::shared_context(Backend::egl);
  const Volume volume = u8_phantom({45, 38, 29});
  Slice3dOptions paged;
  paged.paging = Paging::always;
  paged.page_size = 16;
  Slice3dRenderer renderer(context, paged);
  renderer.set_volume(volume);
  // Opaque only above 250: few bricks, and so few pages, are not empty.
  TransferFunction tf = test::translucent_tf(100);
  tf.opacities = {OpacityPoint{0, 0.0}, OpacityPoint{250, 0.0}, OpacityPoint{255, 0.5}};
  renderer.set_transfer_function(tf);
  const Camera camera = test::view_camera(volume, 30, 20, 48);
  const FrameStats first = renderer.draw(camera, {});
  const FrameStats second = renderer.draw(camera, {});
  std::cout << "pages: " << first.pages_uploaded << " uploaded of 18, then " << second.pages_uploaded << "\n";
  EXPECT_GT(first.pages_uploaded, 0);
  EXPECT_LT(first.pages_uploaded, 18);
  EXPECT_EQ(first.pages_resident, first.pages_uploaded);
  EXPECT_EQ(second.pages_uploaded, 0);
}

// A pool a little smaller than the visible pages streams each frame in two
// runs; the pages a run finds resident must survive the filling of its
// missing ones, or recycling in drawing order evicts each page just before
// it is needed and every frame uploads nearly all of them again.
TEST(Paging, AFrameStreamedInRunsReuploadsOnlyWhatThePoolCannotHold) {
  Context& context = test::shared_context(Backend::egl);
  const Volume volume = u8_phantom({45, 38, 29});
  const Camera camera = test::view_camera(volume, 30, 20, 48);
  Slice3dOptions paged;
  paged.paging = Paging::always;
  paged.page_size = 16;
  int64_t visible = 0;
  {
    Slice3dRenderer all(context, paged);
    all.set_volume(volume);
    all.set_transfer_function(test::translucent_tf(100));
    visible = all.draw(camera, {}).pages_resident;
  }
  ASSERT_GE(visible, 8);
  paged.max_pages = visible - 2;
  Slice3dRenderer renderer(context, paged);
  renderer.set_volume(volume);
  renderer.set_transfer_function(test::translucent_tf(100));
  const FrameStats first = renderer.draw(camera, {});
  EXPECT_EQ(first.page_runs, 2);
  EXPECT_EQ(first.pages_uploaded, visible);
  for (int frame = 2; frame <= 4; ++frame) {
    const FrameStats next = renderer.draw(camera, {});
    std::cout << "frame " << frame << ": " << next.pages_uploaded << " of " << visible << " pages uploaded through "
              << paged.max_pages << " slots\n";
    // Each run refills at most the pages the other run took: 2 (visible - slots).
    EXPECT_LE(next.pages_uploaded, 2 * (visible - paged.max_pages)) << "frame " << frame;
  }
}

// Where rays turn opaque, early termination may end them at other samples
// once rows are cut at pages: the images differ by less than its epsilon.
TEST(Paging, WithEarlyTerminationThePathsDifferByLessThanItsEpsilon) {
  Context& context = test::shared_context(Backend::egl);
  const Volume volume = u8_phantom({45, 38, 29});
  TransferFunction tf = test::translucent_tf(100);
  tf.opacities = {OpacityPoint{0, 0.0}, OpacityPoint{100, 0.0}, OpacityPoint{140, 0.9}, OpacityPoint{255, 1.0}};
  const Slice3dOptions single{.texel_format = TexelFormat::native};
  Slice3dOptions paged = single;
  paged.paging = Paging::always;
  paged.page_size = 16;
  paged.max_pages = 4;
  Slice3dRenderer one(context, single), small(context, paged);
  for (Slice3dRenderer* r : {&one, &small}) {
    r->set_volume(volume);
    r->set_transfer_function(tf);
  }
  const Camera camera = test::view_camera(volume, 30, 20, 56);
  one.draw(camera, {});
  small.draw(camera, {});
  const Image a = one.read_image();
  float peak = 0;
  for (const glm::vec4& p : a.pixels) peak = std::max(peak, p.w);
  EXPECT_GT(peak, 1.0 - kTerminationEpsilon) << "the premise: rays are terminated";
  const double d = compare_images(small.read_image(), a).max_abs;
  std::cout << "opaque: pool of 4 vs one texture max " << d << "\n";
  EXPECT_LE(d, kTerminationEpsilon + 1e-5);
}

// One frame in each texel format a volume may take: its own (R8, R16),
// floats, what `automatic` chooses in one texture, and paged.
struct TexelFormatFrames {
  FrameStats native, widened, floats, automatic, paged;
  Image native_image, widened_image, floats_image, paged_image;
};

class TexelFormatRenderers {
 public:
  TexelFormatRenderers(Context& context, const Volume& volume, const TransferFunction& tf)
      : native_(context, {.texel_format = TexelFormat::native}),
        widened_(context, {.texel_format = TexelFormat::r16}),
        floats_(context, {.texel_format = TexelFormat::float32}),
        automatic_(context),
        paged_(context, {.paging = Paging::always, .page_size = 16}) {
    for (Slice3dRenderer* r : {&native_, &widened_, &floats_, &automatic_, &paged_}) {
      r->set_volume(volume);
      r->set_transfer_function(tf);
    }
  }

  TexelFormatFrames draw(const Camera& camera, const test::CompositingMode& mode) {
    RenderParams params;
    mode.apply(params);
    TexelFormatFrames f;
    f.native = native_.draw(camera, params);
    f.native_image = native_.read_image();
    f.widened = widened_.draw(camera, params);
    f.widened_image = widened_.read_image();
    f.floats = floats_.draw(camera, params);
    f.floats_image = floats_.read_image();
    f.automatic = automatic_.draw(camera, params);
    f.paged = paged_.draw(camera, params);
    f.paged_image = paged_.read_image();
    return f;
  }

 private:
  Slice3dRenderer native_, widened_, floats_, automatic_, paged_;
};

// 8-bit data held as floats or widened to R16 samples the same trilinear
// field with float weights instead of 8-bit ones: within the 8-bit weights'
// rounding of the R8 image, no further from the reference, at 4 or 2 bytes a
// voxel, and R16 gives the floats' image (but for float rounding); on a software
// rasteriser one of them is the default for a volume held in one texture
// (floats on an Intel CPU), and pages stay R8.
TEST(TexelFormat, EightBitDataWidenedIsTheR8ImageWithFinerWeights) {
  Context& context = test::shared_context(Backend::egl);
  const Volume volume = u8_phantom({45, 38, 29});
  const TransferFunction tf = test::translucent_tf(100);
  TexelFormatRenderers renderers(context, volume, tf);
  const bool software = context.capabilities().software_rasteriser;
  for (const test::CompositingMode& mode : test::kCompositingModes) {
    const Camera camera = test::view_camera(volume, 30, 20, 56);
    const TexelFormatFrames f = renderers.draw(camera, mode);
    EXPECT_EQ(f.native.texture_bytes, volume.voxel_count());
    EXPECT_EQ(f.widened.texture_bytes, 2 * f.native.texture_bytes);
    EXPECT_EQ(f.floats.texture_bytes, 4 * f.native.texture_bytes);
    EXPECT_EQ(f.automatic.texture_bytes, !software            ? f.native.texture_bytes
                                         : host_cpu_is_intel() ? f.floats.texture_bytes
                                                               : f.widened.texture_bytes);
    const double widened_apart = compare_images(f.widened_image, f.floats_image).max_abs;
    std::cout << mode.name << ": R16 vs R32F max " << widened_apart << "\n";
    // The same values but for float rounding (c * 257 / 65535 against c /
    // 255), which the corrected table magnifies: measured up to 8.2e-6.
    EXPECT_LE(widened_apart, 5e-5) << mode.name;
    EXPECT_LE(compare_images(f.paged_image, f.native_image).max_abs, 1e-6) << "pages stay R8";
    ReferenceParams ref;
    ref.shading = mode.shading;
    ref.mip = mode.mip;
    const Image reference = render_reference(volume, tf, camera, ref);
    const ErrorMetrics narrow_error = compare_images(f.native_image, reference);
    const ErrorMetrics wide_error = compare_images(f.floats_image, reference);
    const double apart = compare_images(f.floats_image, f.native_image).max_abs;
    std::cout << mode.name << ": R32F vs R8 max " << apart << "; RMSE against the reference R8 " << narrow_error.rmse
              << ", R32F " << wide_error.rmse << "\n";
    EXPECT_GT(apart, 0.0) << mode.name << ": the weights differ";
    // Shading differences the samples: its gradients move most.
    EXPECT_LE(apart, mode.shading ? 2.5e-2 : 4e-3) << mode.name;
    EXPECT_LE(wide_error.rmse, narrow_error.rmse * 1.02) << mode.name;
  }
}

// 16-bit data filters with float weights as R16 and as floats: the same
// image either way (float rounding), at 4 bytes a voxel instead of 2; pages
// stay R16, and differ from one texture by the float rounding of their
// texture coordinates (measured up to 2.6e-5, shaded).
TEST(TexelFormat, SixteenBitDataAsFloatsIsTheR16Image) {
  Context& context = test::shared_context(Backend::egl);
  const Volume volume = u8_phantom({45, 38, 29}, VoxelType::u16);
  TexelFormatRenderers renderers(context, volume, test::translucent_tf(100));
  const bool floats_by_default = context.capabilities().software_rasteriser && host_cpu_is_intel();
  for (const test::CompositingMode& mode : test::kCompositingModes) {
    const Camera camera = test::view_camera(volume, 30, 20, 56);
    const TexelFormatFrames f = renderers.draw(camera, mode);
    EXPECT_EQ(f.native.texture_bytes, 2 * volume.voxel_count());
    EXPECT_EQ(f.widened.texture_bytes, f.native.texture_bytes) << "16-bit data is R16 already";
    EXPECT_EQ(compare_images(f.widened_image, f.native_image).max_abs, 0.0) << mode.name;
    EXPECT_EQ(f.floats.texture_bytes, 2 * f.native.texture_bytes);
    EXPECT_EQ(f.automatic.texture_bytes, floats_by_default ? f.floats.texture_bytes : f.native.texture_bytes);
    EXPECT_GT(f.paged.pages_resident, 0);
    const double apart = compare_images(f.floats_image, f.native_image).max_abs;
    const double paged_apart = compare_images(f.paged_image, f.native_image).max_abs;
    std::cout << mode.name << ": R32F vs R16 max " << apart << ", paged (R16) vs R16 " << paged_apart << "\n";
    EXPECT_LE(apart, 1e-6) << mode.name;
    EXPECT_LE(paged_apart, 1e-4) << mode.name;
  }
}

// Wider than llvmpipe's 2048 texels: slice3d pages it (no fallback to slice2d).
TEST(Paging, AVolumePastTheTextureLimitRendersInSlice3d) {
  Context& context = test::shared_context(Backend::egl);
  PhantomParams pp;
  pp.dims = {std::max(2100, context.capabilities().max_3d_texture_size + 52), 40, 30};
  pp.spacing = {8.0 / pp.dims.x, 0.15, 0.2};   // a box 8 x 6 x 6
  const Volume volume = make_gaussian_blob(pp, 0.3);
  const TransferFunction tf = test::blob_ramp_tf();
  auto renderer = make_renderer(RenderMode::slice3d, context);
  renderer->set_volume(volume);
  renderer->set_transfer_function(tf);
  for (double azimuth : {90.0, 20.0}) {
    const Camera camera = test::view_camera(volume, azimuth, 10, 48);
    RenderParams params;
    params.sample_distance = 0.05;
    const FrameStats stats = renderer->draw(camera, params);
    const Image reference = render_reference(volume, tf, camera);
    const ErrorMetrics e = compare_images(renderer->read_image(), reference);
    std::cout << pp.dims.x << "x40x30 at azimuth " << azimuth << ": " << stats.pages_resident << " pages, "
              << stats.page_runs << " runs, RMSE " << e.rmse << "\n";
    EXPECT_GT(stats.pages_resident, 0);
    EXPECT_GT(covered_fraction(reference), 0.2);
    EXPECT_LE(e.rmse, 2e-3);
  }
}

}  // namespace
}  // namespace lamina
