// slice3d skipping: empty-space skipping changes no pixel, early ray
// termination stays within its epsilon, classification follows the transfer
// function at once, and a frame builds nothing it does not need.
#include <gtest/gtest.h>

#include <cstdio>

#include "render/render_test_support.h"
#include "lamina/render/slice3d/renderer.h"
#include "support/test_support.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/phantoms.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

RenderParams with(bool skip, bool terminate) {
  RenderParams params;
  params.skip_empty_space = skip;
  params.early_termination = terminate;
  params.count_samples = true;
  return params;
}

struct Frame {
  Image image;
  FrameStats stats;
};

Frame render(VolumeRenderer& renderer, const Camera& camera, const RenderParams& params) {
  Frame f;
  f.stats = renderer.draw(camera, params);
  f.image = renderer.read_image();
  return f;
}

// Gives every renderer the volume and the transfer function.
void load(std::initializer_list<Slice3dRenderer*> renderers, const Volume& volume, const TransferFunction& tf) {
  for (Slice3dRenderer* r : renderers) {
    r->set_volume(volume);
    r->set_transfer_function(tf);
  }
}

// The largest difference of two frames of the same view, printed with the
// samples each took; the view must show something.
double max_difference(const std::string& what, const Frame& a, const std::string& a_side, const Frame& b,
                      const std::string& b_side) {
  const double apart = compare_images(a.image, b.image).max_abs;
  std::cout << what << ": " << a.stats.samples << " samples " << a_side << ", " << b.stats.samples << " " << b_side
            << "; max difference " << apart << "\n";
  EXPECT_GT(covered_fraction(b.image), 0.02) << what;
  return apart;
}

struct SkipCase {
  const char* name;
  double azimuth, elevation;
  bool perspective;
  double zoom;
};

class SkipTest : public ::testing::TestWithParam<SkipCase> {};

// Every pixel samples its own ray's points on the planes, each point in
// exactly one box, so the image differs only by the float rounding of how
// the samples of a ray are grouped into blends.
TEST_P(SkipTest, SkippingChangesNoPixel) {
  const SkipCase c = GetParam();
  const std::string path = test::data_file("ct_aneurism_256x256x256_u8.vti");
  const Volume volume = read_volume(path);
  auto renderer = make_renderer(RenderMode::slice3d, test::shared_context(Backend::egl));
  renderer->set_volume(volume);
  renderer->set_transfer_function(test::vessel_tf());
  const Camera camera = test::view_camera(volume, c.azimuth, c.elevation, 128, c.perspective, c.zoom);
  for (bool preintegrated : {false, true}) {
    RenderParams off = with(false, false), on = with(true, false);
    off.preintegrated = on.preintegrated = preintegrated;
    const Frame all = render(*renderer, camera, off);
    const Frame skipped = render(*renderer, camera, on);
    const ErrorMetrics e = compare_images(skipped.image, all.image);
    std::cout << "aneurism " << c.name << (preintegrated ? " pre-integrated" : "") << ": bricks "
              << skipped.stats.bricks_drawn << " / " << skipped.stats.bricks_total << ", fragments "
              << skipped.stats.fragments_shaded << " shaded (vs " << all.stats.fragments_shaded << "), samples "
              << skipped.stats.samples << " taken, " << skipped.stats.samples_skipped << " skipped (vs "
              << all.stats.samples << "), " << skipped.stats.triangles << " triangles; max difference " << e.max_abs << "\n";
    if (!preintegrated) write_png(test::scratch_dir(std::string("skip-") + c.name) + "/slice3d.png", skipped.image, glm::vec3(0.0f));
    EXPECT_GT(covered_fraction(all.image), 0.02);
    EXPECT_LE(e.max_abs, 1e-6);
    // Pre-integrated slabs reach into the next bricks, so fewer are empty.
    const double kept = preintegrated ? 0.7 : 0.35;
    EXPECT_LT(skipped.stats.bricks_drawn, kept * double(skipped.stats.bricks_total));
    EXPECT_EQ(all.stats.bricks_drawn, all.stats.bricks_total);
    EXPECT_LT(skipped.stats.samples, kept * double(all.stats.samples));
    EXPECT_GT(skipped.stats.samples_skipped, (1 - kept) * double(all.stats.samples));
    EXPECT_EQ(all.stats.samples_skipped, 0) << "nothing is skipped with skipping off";
    // The estimate of what a frame without skipping takes is the count of one, up to the polygons' edges.
    EXPECT_NEAR(double(skipped.stats.samples + skipped.stats.samples_skipped), double(all.stats.samples),
                0.02 * double(all.stats.samples));
  }
}

INSTANTIATE_TEST_SUITE_P(Views, SkipTest,
                         ::testing::Values(SkipCase{"oblique", 30, 20, false, 1},
                                           // Axis view: planes lie on the bricks' shared faces.
                                           SkipCase{"axis", 0, 0, false, 1},
                                           SkipCase{"perspective", -40, 25, true, 1},
                                           // Zoomed in: bricks outside the frustum are culled.
                                           SkipCase{"close", 60, -10, true, 2.5}),
                         [](const auto& info) { return std::string(info.param.name); });

// A box of the brick tree may hold empty bricks; the planes at the ends of a
// fragment's run that lie in them are dropped (trim_empty_bricks). Their
// samples are transparent, so the image is the same (but for the float
// rounding of grouping samples into other boxes: with trimming the tree
// makes larger ones), in every compositing mode, with early termination
// too, orthographic and perspective, and fewer samples are taken though the
// boxes hold more empty bricks (pre-integrated: hardly more).
TEST(Skip, TrimmingEmptyBricksChangesNoPixel) {
  const std::string path = test::data_file("ct_aneurism_256x256x256_u8.vti");
  const Volume volume = read_volume(path);
  Context& context = test::shared_context(Backend::egl);
  Slice3dRenderer trimmed(context), whole(context, Slice3dOptions{.trim_empty_bricks = false});
  load({&trimmed, &whole}, volume, test::vessel_tf());
  for (bool perspective : {false, true})
    for (const test::CompositingMode& mode : test::kCompositingModes) {
      if (mode.mip) continue;  // MIP skips no brick
      const Camera camera = test::view_camera(volume, 30, 20, 128, perspective);
      RenderParams params = with(true, true);
      mode.apply(params);
      params.sample_distance = 4.0 / 3.0;  // 0.75 per voxel: large leaves, many empty bricks in them
      const Frame a = render(trimmed, camera, params), b = render(whole, camera, params);
      const std::string what = std::string("aneurism ") + mode.name + (perspective ? " (perspective)" : "");
      EXPECT_LE(max_difference(what, a, "trimmed", b, "without"), 1e-6) << mode.name;
      // Pre-integration's bricks reach into their neighbours: fewer are
      // empty, and the larger boxes hold some it must sample.
      EXPECT_LT(double(a.stats.samples), (mode.preintegrated ? 1.1 : 0.9) * double(b.stats.samples)) << mode.name;
      EXPECT_LT(a.stats.slab_polygons, b.stats.slab_polygons) << mode.name << ": larger boxes";
    }
}

// From 1.5 samples per voxel the walk goes on in 4-voxel cells inside the
// first and the last drawn brick of a run (Slice3dOptions::trim_cell_size):
// the same image, far fewer samples on the aneurism's thin vessels.
TEST(Skip, TrimmingEmptyCellsChangesNoPixel) {
  const std::string path = test::data_file("ct_aneurism_256x256x256_u8.vti");
  const Volume volume = read_volume(path);
  Context& context = test::shared_context(Backend::egl);
  Slice3dRenderer cells(context), bricks(context, Slice3dOptions{.trim_cell_size = 0});
  load({&cells, &bricks}, volume, test::vessel_tf());
  for (bool perspective : {false, true})
    for (const test::CompositingMode& mode : test::kCompositingModes) {
      if (mode.mip || mode.preintegrated) continue;  // MIP skips no brick; pre-integration trims bricks only
      const Camera camera = test::view_camera(volume, 30, 20, 128, perspective);
      RenderParams params = with(true, true);
      mode.apply(params);
      for (double d : {0.5, 1.75}) {
        params.sample_distance = d;
        const Frame a = render(cells, camera, params), b = render(bricks, camera, params);
        char distance[32];
        std::snprintf(distance, sizeof distance, ", d %g", d);
        const std::string what = std::string("aneurism ") + mode.name + (perspective ? " (perspective)" : "") + distance;
        EXPECT_LE(max_difference(what, a, "with cells", b, "with bricks"), 1e-6) << what;
        EXPECT_LT(double(a.stats.samples), 0.8 * double(b.stats.samples)) << what;
      }
      // Below the rate where a cell spans 2 planes, bricks only: the same samples.
      params.sample_distance = 2.5;
      EXPECT_EQ(render(cells, camera, params).stats.samples, render(bricks, camera, params).stats.samples) << mode.name;
    }
}

// Solid parts (the engine) leave fewer cells empty than vessels do, but the
// cells still drop samples at their surfaces, and change no pixel.
TEST(Skip, CellsTrimSolidPartsToo) {
  const std::string path = test::data_file("ct_engine_256x256x128_u8.vti");
  const Volume volume = read_volume(path);
  Context& context = test::shared_context(Backend::egl);
  Slice3dRenderer cells(context), bricks(context, Slice3dOptions{.trim_cell_size = 0});
  load({&cells, &bricks}, volume, resolve_transfer_function("default", volume));
  const Camera camera = test::view_camera(volume, 30, 20, 96);
  RenderParams params = with(true, true);
  params.sample_distance = 0.5;
  const Frame a = render(cells, camera, params), b = render(bricks, camera, params);
  EXPECT_LE(max_difference("engine", a, "with cells", b, "with bricks"), 1e-6);
  EXPECT_LT(a.stats.samples, b.stats.samples);
}

TEST(Skip, FrustumCullingDropsBricksOutOfView) {
  const std::string path = test::data_file("ct_aneurism_256x256x256_u8.vti");
  const Volume volume = read_volume(path);
  auto renderer = make_renderer(RenderMode::slice3d, test::shared_context(Backend::egl));
  renderer->set_volume(volume);
  renderer->set_transfer_function(test::vessel_tf());
  const int64_t whole = render(*renderer, test::view_camera(volume, 20, 10, 64), with(true, false)).stats.bricks_drawn;
  const int64_t close =
      render(*renderer, test::view_camera(volume, 20, 10, 64, false, 4), with(true, false)).stats.bricks_drawn;
  std::cout << "bricks drawn: " << whole << " for the whole volume, " << close << " zoomed in 4x\n";
  EXPECT_LT(close, 0.75 * double(whole));
}

// A changed transfer function reclassifies the bricks at once: the image is
// the one a fresh renderer makes.
TEST(Skip, ReclassifiesWhenTheTransferFunctionChanges) {
  const std::string path = test::data_file("ct_aneurism_256x256x256_u8.vti");
  const Volume volume = read_volume(path);
  const Camera camera = test::view_camera(volume, -30, 15, 96);
  Context& context = test::shared_context(Backend::egl);
  auto renderer = make_renderer(RenderMode::slice3d, context);
  renderer->set_volume(volume);
  renderer->set_transfer_function(test::vessel_tf(150));
  const Frame narrow = render(*renderer, camera, with(true, true));
  renderer->set_transfer_function(test::vessel_tf(20));
  const Frame wide = render(*renderer, camera, with(true, true));
  auto fresh = make_renderer(RenderMode::slice3d, context);
  fresh->set_volume(volume);
  fresh->set_transfer_function(test::vessel_tf(20));
  const Frame expected = render(*fresh, camera, with(true, true));
  std::cout << "bricks drawn: " << narrow.stats.bricks_drawn << " opaque from 150, " << wide.stats.bricks_drawn
            << " from 20\n";
  EXPECT_GT(wide.stats.bricks_drawn, narrow.stats.bricks_drawn);
  EXPECT_EQ(compare_images(wide.image, expected.image).max_abs, 0.0);
  EXPECT_EQ(wide.stats.bricks_drawn, expected.stats.bricks_drawn);
  // And back: the narrow function again gives the narrow image.
  renderer->set_transfer_function(test::vessel_tf(150));
  EXPECT_EQ(compare_images(render(*renderer, camera, with(true, true)).image, narrow.image).max_abs, 0.0);
}

const char* test_name(TerminationTest t) {
  return t == TerminationTest::framebuffer_fetch ? "framebuffer fetch" : "depth marking";
}

// Front to back with termination against back to front without: the
// neglected light is at most epsilon per channel (plus float rounding of
// the other compositing order), whichever test finds the opaque pixels.
TEST(Skip, EarlyTerminationStaysWithinEpsilon) {
  const std::string path = test::data_file("ct_engine_256x256x128_u8.vti");
  const Volume volume = read_volume(path);
  Context& context = test::shared_context(Backend::egl);
  for (TerminationTest test : {TerminationTest::framebuffer_fetch, TerminationTest::depth_marking}) {
    if (test == TerminationTest::framebuffer_fetch && !context.capabilities().framebuffer_fetch) {
      std::cout << "skipped framebuffer fetch: " << context.gl_renderer() << " lacks GL_EXT_shader_framebuffer_fetch\n";
      continue;
    }
    Slice3dRenderer renderer(context, Slice3dOptions{.termination_test = test});
    renderer.set_volume(volume);
    renderer.set_transfer_function(test::metal_tf());
    for (bool perspective : {false, true}) {
      const Camera camera = test::view_camera(volume, -35, 25, 128, perspective);
      const Frame all = render(renderer, camera, with(false, false));
      const Frame terminated = render(renderer, camera, with(false, true));
      const Frame both = render(renderer, camera, with(true, true));
      const ErrorMetrics e = compare_images(terminated.image, all.image);
      const ErrorMetrics b = compare_images(both.image, all.image);
      std::cout << "engine metal" << (perspective ? " (perspective)" : "") << ", " << test_name(test)
                << ": early termination shades " << terminated.stats.samples << " of " << all.stats.samples
                << " samples (" << terminated.stats.fragments_shaded << " of " << all.stats.fragments_shaded
                << " fragments), max difference " << e.max_abs << "; with skipping too " << both.stats.samples
                << " samples, max difference " << b.max_abs << "\n";
      write_png(test::scratch_dir(std::string("terminate") + (perspective ? "-perspective" : "")) + "/slice3d.png",
                terminated.image, glm::vec3(0.0f));
      EXPECT_GT(covered_fraction(all.image), 0.15);
      EXPECT_LE(e.max_abs, kTerminationEpsilon + 1e-5);
      EXPECT_LE(b.max_abs, kTerminationEpsilon + 1e-5);
      EXPECT_GT(e.max_abs, 0.0) << "the front-to-back path was not taken";
      EXPECT_LT(terminated.stats.samples, 0.8 * double(all.stats.samples));
      EXPECT_LT(both.stats.samples, terminated.stats.samples);
      EXPECT_GT(terminated.stats.samples_skipped, 0.2 * double(all.stats.samples));
      if (test == TerminationTest::depth_marking) {
        // Marking passes between slabs, and the depth test rejecting fragments after them.
        EXPECT_LT(terminated.stats.fragments_shaded, all.stats.fragments_shaded);
        EXPECT_GT(terminated.stats.draw_calls, 2);
      } else {
        EXPECT_EQ(terminated.stats.draw_calls, 1) << "one draw of one slab per box, no passes";
      }
    }
  }
}

// With framebuffer fetch a fragment stops its ray where the composite of
// all the boxes in front turns opaque, so the boxes of skipping end each ray
// at the sample one box of the whole volume ends it at: the images agree
// but for float rounding, and skipping takes fewer samples than depth
// marking, whose fragments stop only where their own box is opaque.
TEST(Skip, FramebufferFetchEndsRaysWhereOneBoxDoes) {
  const std::string path = test::data_file("ct_engine_256x256x128_u8.vti");
  const Volume volume = read_volume(path);
  Context& context = test::shared_context(Backend::egl);
  if (!context.capabilities().framebuffer_fetch)
    GTEST_SKIP() << context.gl_renderer() << " lacks GL_EXT_shader_framebuffer_fetch";
  // Without trimming, whose cheaper empty bricks let the tree make the metal one box.
  Slice3dRenderer fetch(context, Slice3dOptions{.termination_test = TerminationTest::framebuffer_fetch,
                                                .trim_empty_bricks = false});
  Slice3dRenderer marking(context, Slice3dOptions{.termination_test = TerminationTest::depth_marking,
                                                  .trim_empty_bricks = false});
  for (Slice3dRenderer* r : {&fetch, &marking}) {
    r->set_volume(volume);
    r->set_transfer_function(test::metal_tf());
  }
  for (bool perspective : {false, true}) {
    const Camera camera = test::view_camera(volume, 50, -20, 128, perspective);
    const Frame one_box = render(fetch, camera, with(false, true));
    const Frame boxes = render(fetch, camera, with(true, true));
    const Frame marked = render(marking, camera, with(true, true));
    const ErrorMetrics e = compare_images(boxes.image, one_box.image);
    std::cout << "engine metal" << (perspective ? " (perspective)" : "") << ": " << boxes.stats.samples
              << " samples in " << boxes.stats.slab_polygons << " boxes (" << marked.stats.samples
              << " with depth marking), max difference to one box " << e.max_abs << ", p99 " << e.p99 << "\n";
    EXPECT_GT(boxes.stats.slab_polygons, 10);
    EXPECT_LE(e.max_abs, 1e-5);
    EXPECT_LT(boxes.stats.samples, marked.stats.samples);
  }
}

TEST(Skip, MipIgnoresTheSkippingFlags) {
  PhantomParams pp;
  pp.dims = {40, 36, 30};
  const Volume volume = make_marschner_lobb(pp);
  auto renderer = make_renderer(RenderMode::slice3d, test::shared_context(Backend::egl));
  renderer->set_volume(volume);
  renderer->set_transfer_function(*make_preset("grayscale", volume));
  RenderParams on = with(true, true), off = with(false, false);
  on.mip = off.mip = true;
  const Camera camera = test::view_camera(volume, 20, 30, 64);
  const Frame a = render(*renderer, camera, on), b = render(*renderer, camera, off);
  EXPECT_EQ(compare_images(a.image, b.image).max_abs, 0.0);
  EXPECT_GT(covered_fraction(a.image), 0.3);
}

// No pre-integration table without --preintegrated, and it is rebuilt only
// when what it depends on changed (gradients are computed in the shader).
TEST(Skip, BuildsOnlyWhatTheFrameNeeds) {
  PhantomParams pp;
  pp.dims = {24, 24, 24};
  const Volume volume = make_marschner_lobb(pp);
  Slice3dRenderer renderer(test::shared_context(Backend::egl));
  renderer.set_volume(volume);
  TransferFunction tf = *make_preset("iso", volume);
  renderer.set_transfer_function(tf);
  const Camera camera = test::view_camera(volume, 10, 10, 32);
  RenderParams params;
  renderer.draw(camera, params);
  EXPECT_EQ(renderer.preintegration_builds(), 0);
  params.shading = true;
  renderer.draw(camera, params);
  EXPECT_EQ(renderer.preintegration_builds(), 0);
  params.preintegrated = true;
  renderer.draw(camera, params);
  renderer.draw(test::view_camera(volume, 50, 10, 32), params);  // same distance, other view
  EXPECT_EQ(renderer.preintegration_builds(), 1);
  params.sample_distance = 0.3;
  renderer.draw(camera, params);
  EXPECT_EQ(renderer.preintegration_builds(), 2) << "a new sample distance needs a new table";
  renderer.set_transfer_function(tf);
  renderer.draw(camera, params);
  EXPECT_EQ(renderer.preintegration_builds(), 2) << "the same transfer function again";
  tf.opacities[2].alpha = 0.3;
  renderer.set_transfer_function(tf);
  renderer.draw(camera, params);
  EXPECT_EQ(renderer.preintegration_builds(), 3);
}

}  // namespace
}  // namespace lamina
