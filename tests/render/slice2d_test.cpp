// slice2d: the analytic box from every side, real CT against the reference at
// 0, 30, 44.9 and 45.1 degrees, the stack-switch "pop", MIP and shading, stacks
// built on demand, and the automatic fallback for a volume past the 3D limit.
#include <gtest/gtest.h>

#include "lamina/common/error.h"
#include "lamina/reference/reference.h"
#include "render/render_test_support.h"
#include "lamina/render/slice2d.h"
#include "support/test_support.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/phantoms.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

const glm::dvec3 kColor(0.9, 0.55, 0.2);

RenderParams slice2d_params() { return {}; }

using test::BoxView;

class Slice2dBoxTest : public ::testing::TestWithParam<BoxView> {};

// The chord weighting makes a homogeneous box exact from any side, whichever
// stack is used and however obliquely the rays cross its planes.
TEST_P(Slice2dBoxTest, MatchesTheExactChordOpacity) {
  const BoxView v = GetParam();
  const test::ChordBoxScene box = test::chord_box_scene(kColor, v);
  FrameStats stats;
  const Image image = test::render_gl_mode(RenderMode::slice2d, test::shared_context(Backend::egl), box.volume, box.tf,
                                           box.camera, slice2d_params(), &stats);
  const Image& expected = box.expected;
  const ErrorMetrics e = compare_images(image, expected);
  std::cout << "slice2d box " << v.name << ": RMSE " << e.rmse << ", max " << e.max_abs << ", " << stats.slices
            << " slices\n";
  EXPECT_GT(covered_fraction(expected), 0.2);
  EXPECT_LE(e.rmse, 1e-3);
  EXPECT_DOUBLE_EQ(stats.sample_distance, 0.35);
}

INSTANTIATE_TEST_SUITE_P(Views, Slice2dBoxTest,
                         ::testing::Values(BoxView{"front", 0, 0, false, 1}, BoxView{"side", 90, 0, false, 1},
                                           BoxView{"top", 0, 90, false, 1}, BoxView{"at_44_9", 44.9, 0, false, 1},
                                           BoxView{"at_45_1", 45.1, 0, false, 1},
                                           BoxView{"oblique", -125, -40, false, 1.2},
                                           BoxView{"perspective", 30, 20, true, 1},
                                           BoxView{"inside", 20, 10, true, 10}),
                         [](const auto& info) { return std::string(info.param.name); });

// Real CT against the reference at 2 planes per voxel, on both sides of the
// stack switch at 45 degrees, and the switch's "pop": the change between
// 44.9 and 45.1 degrees, where the x stack gives way to the z stack. The
// reference itself changes over those 0.2 degrees (the skin's sharp edges
// move by a sixth of a pixel); the rest of the pop is the two stacks sampling
// different points, which is bounded by their errors against the reference:
// with the opacity correction d / cos(theta) both sides are equally bright.
TEST(Slice2d, MatchesTheReferenceAcrossTheStackSwitch) {
  const std::string path = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Volume volume = read_volume(path);
  const TransferFunction tf = *make_preset("ct-skin-bone", volume);
  Context& context = test::shared_context(Backend::egl);
  auto renderer = make_renderer(RenderMode::slice2d, context);
  renderer->set_volume(volume);
  renderer->set_transfer_function(tf);
  const std::string dir = test::scratch_dir("slice2d-head");
  std::vector<Image> images, references;
  for (double azimuth : {0.0, 30.0, 44.9, 45.1}) {
    const Camera camera = test::view_camera(volume, azimuth, 10, 96);
    references.push_back(render_reference(volume, tf, camera));
    renderer->draw(camera, slice2d_params());
    images.push_back(renderer->read_image());
    const ErrorMetrics e = compare_images(images.back(), references.back());
    std::cout << "slice2d head at azimuth " << azimuth << ": RMSE " << e.rmse << ", max " << e.max_abs << "\n";
    write_png(dir + "/slice2d_" + std::to_string(azimuth) + ".png", images.back(), glm::vec3(0.0f));
    EXPECT_GT(covered_fraction(references.back()), 0.2);
    EXPECT_LE(e.rmse, 5e-3) << "azimuth " << azimuth;
  }
  const double pop = compare_images(images[2], images[3]).rmse;
  const double reference_change = compare_images(references[2], references[3]).rmse;
  std::cout << "slice2d head: 44.9 -> 45.1 degrees changes by RMSE " << pop << " (max "
            << compare_images(images[2], images[3]).max_abs << "); the reference by " << reference_change << "\n";
  EXPECT_LE(pop, 8e-3);
  EXPECT_LE(pop, compare_images(images[2], references[2]).rmse + compare_images(images[3], references[3]).rmse);
}

// The engine (256x256x128) against the reference at 0, 30, 44.9 and 45.1
// degrees, at 1 and 2 planes per voxel.
TEST(Slice2d, EngineMatchesTheReference) {
  const std::string path = test::data_file("ct_engine_256x256x128_u8.vti");
  const Volume volume = read_volume(path);
  TransferFunction tf;
  tf.colors = {ColorPoint{0, {0.0, 0.0, 0.0}}, ColorPoint{80, {0.55, 0.35, 0.2}},
               ColorPoint{150, {0.85, 0.75, 0.6}}, ColorPoint{255, {1.0, 1.0, 1.0}}};
  tf.opacities = {OpacityPoint{0, 0.0}, OpacityPoint{70, 0.0}, OpacityPoint{120, 0.06}, OpacityPoint{200, 0.2},
                  OpacityPoint{255, 0.4}};
  tf.opacity_unit_distance = 1.0;
  Context& context = test::shared_context(Backend::egl);
  auto renderer = make_renderer(RenderMode::slice2d, context);
  renderer->set_volume(volume);
  renderer->set_transfer_function(tf);
  std::vector<Image> at_2;
  for (double azimuth : {0.0, 30.0, 44.9, 45.1}) {
    const Camera camera = test::view_camera(volume, azimuth, 20, 96);
    const Image reference = render_reference(volume, tf, camera);
    for (double per_voxel : {1.0, 2.0}) {
      RenderParams params = slice2d_params();
      params.sample_distance = 1.0 / per_voxel;
      renderer->draw(camera, params);
      const Image image = renderer->read_image();
      const ErrorMetrics e = compare_images(image, reference);
      std::cout << "slice2d engine at azimuth " << azimuth << ", " << per_voxel << " slices/voxel: RMSE " << e.rmse
                << ", max " << e.max_abs << "\n";
      EXPECT_LE(e.rmse, per_voxel == 2.0 ? 4e-3 : 8e-3) << "azimuth " << azimuth;
      if (per_voxel == 2.0) at_2.push_back(image);
    }
  }
  const double pop = compare_images(at_2[2], at_2[3]).rmse;
  std::cout << "slice2d engine: 44.9 -> 45.1 degrees changes by RMSE " << pop << "\n";
  EXPECT_LE(pop, 4e-3);
}

// Planes between the samples (Rezk-Salama's intermediate slices) bring the
// image closer to the reference: the RMSE falls from 1 to 8 planes per voxel.
TEST(Slice2d, IntermediateSlicesConverge) {
  PhantomParams pp;
  pp.dims = {40, 40, 40};
  const Volume volume = make_marschner_lobb(pp);
  const TransferFunction tf = test::phantom_band_tf(0.3, 0.5);
  const Camera camera = test::view_camera(volume, 35, 25, 80);
  const Image reference = render_reference(volume, tf, camera);
  Context& context = test::shared_context(Backend::egl);
  auto renderer = make_renderer(RenderMode::slice2d, context);
  renderer->set_volume(volume);
  renderer->set_transfer_function(tf);
  std::vector<double> rmse;
  for (double per_voxel : {1.0, 2.0, 4.0, 8.0}) {
    RenderParams params = slice2d_params();
    params.sample_distance = 1.0 / per_voxel;
    const FrameStats stats = renderer->draw(camera, params);
    rmse.push_back(compare_images(renderer->read_image(), reference).rmse);
    std::cout << "slice2d Marschner-Lobb at " << per_voxel << " slices/voxel (" << stats.slices << "): RMSE "
              << rmse.back() << "\n";
    EXPECT_GE(stats.slices, int64_t(40 * per_voxel) - 1);
  }
  for (size_t i = 1; i < rmse.size(); ++i) EXPECT_LT(rmse[i], rmse[i - 1]) << "step " << i;
  EXPECT_LE(rmse.back(), 0.5 * rmse.front());
}

TEST(Slice2d, MipAndShadingMatchTheReference) {
  const std::string path = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Volume volume = read_volume(path);
  const TransferFunction tf = *make_preset("ct-skin-bone", volume);
  const Camera camera = test::view_camera(volume, 30, 15, 96);
  Context& context = test::shared_context(Backend::egl);
  ReferenceParams rp;
  rp.mip = true;
  RenderParams params = slice2d_params();
  params.mip = true;
  params.sample_distance = 1.5 / 4;
  ErrorMetrics e = compare_images(test::render_gl_mode(RenderMode::slice2d, context, volume, tf, camera, params),
                                  render_reference(volume, tf, camera, rp));
  std::cout << "slice2d MIP head at 4 slices/voxel: RMSE " << e.rmse << ", max " << e.max_abs << "\n";
  EXPECT_LE(e.rmse, 8e-3);

  rp = {};
  rp.shading = true;
  params = slice2d_params();
  params.shading = true;
  const Image reference = render_reference(volume, tf, camera, rp);
  const Image image = test::render_gl_mode(RenderMode::slice2d, context, volume, tf, camera, params);
  e = compare_images(image, reference);
  const double shading_effect = compare_images(test::render_gl_mode(RenderMode::slice2d, context, volume, tf, camera, slice2d_params()), reference).rmse;
  std::cout << "slice2d shaded head: RMSE " << e.rmse << ", max " << e.max_abs << " (unshaded: " << shading_effect
            << ")\n";
  write_png(test::scratch_dir("slice2d-shaded") + "/slice2d.png", image, glm::vec3(0.0f));
  EXPECT_LE(e.rmse, 4e-3);
  EXPECT_GT(shading_effect, 3 * e.rmse);
}

// Only the stack a view needs is built; turning to another axis adds its
// stack, and each holds one texel per voxel in the data's precision.
TEST(Slice2d, StacksAreBuiltOnDemand) {
  PhantomParams pp;
  pp.dims = {20, 24, 18};
  const Volume volume = make_gaussian_blob(pp, 0.25);
  Context& context = test::shared_context(Backend::egl);
  Slice2dRenderer renderer(context);
  renderer.set_volume(volume);
  renderer.set_transfer_function(test::constant_tf(kColor, 0.1, 1.0));
  EXPECT_EQ(renderer.stack_bytes(), 0);
  renderer.draw(test::view_camera(volume, 10, 5, 32), slice2d_params());
  EXPECT_TRUE(renderer.has_stack(2));
  EXPECT_FALSE(renderer.has_stack(0));
  EXPECT_FALSE(renderer.has_stack(1));
  const int64_t one = int64_t(volume.voxel_count()) * 4;   // f32 -> R32F
  EXPECT_EQ(renderer.stack_bytes(), one);
  renderer.draw(test::view_camera(volume, 80, 5, 32), slice2d_params());
  EXPECT_TRUE(renderer.has_stack(0));
  EXPECT_FALSE(renderer.has_stack(1));
  renderer.draw(test::view_camera(volume, 0, -70, 32), slice2d_params());
  EXPECT_TRUE(renderer.has_stack(1));
  EXPECT_EQ(renderer.stack_bytes(), 3 * one);
  std::cout << "slice2d stacks for " << volume.voxel_count() << " voxels: " << renderer.stack_bytes() << " bytes\n";
}

TEST(Slice2d, StackChunksShareTheirBoundaryLayer) {
  EXPECT_EQ(stack_chunks(5, 2048).size(), 1u);
  const std::vector<LayerRange> chunks = stack_chunks(10, 4);
  ASSERT_EQ(chunks.size(), 3u);   // [0, 4), [3, 7), [6, 10)
  EXPECT_EQ(chunks[1].first, 3);
  EXPECT_EQ(chunks[2].first, 6);
  EXPECT_EQ(chunks[2].count, 4);
  for (int l = 0; l + 1 < 10; ++l) {
    bool held = false;
    for (const LayerRange& c : chunks) held |= l >= c.first && l + 1 < c.first + c.count;
    EXPECT_TRUE(held) << "layers " << l << " and " << l + 1;
  }
  EXPECT_EQ(stack_chunks(4, 4).size(), 1u);
  EXPECT_EQ(stack_chunks(1, 4).size(), 1u);
}

// A volume longer than this context's 3D texture limit renders in slice2d
// too, its long stack split into chunks where the array-layer limit is
// smaller, and matches the reference from along and across the long axis.
TEST(Slice2d, AVolumePastThe3dLimitRendersWithLongStacks) {
  Context& context = test::shared_context(Backend::egl);
  const Capabilities& caps = context.capabilities();
  PhantomParams pp;
  pp.dims = {caps.max_3d_texture_size + 52, 6, 7};
  pp.spacing = {8.0 / pp.dims.x, 1.0, 1.0};   // a box 8 x 6 x 7
  const Volume volume = make_gaussian_blob(pp, 0.3);
  const TransferFunction tf = test::blob_ramp_tf();
  Slice2dRenderer renderer(context);
  renderer.set_volume(volume);
  renderer.set_transfer_function(tf);
  for (double azimuth : {90.0, 20.0}) {
    const Camera camera = test::view_camera(volume, azimuth, 10, 48);
    RenderParams params = slice2d_params();
    params.sample_distance = azimuth == 90.0 ? pp.spacing.x : 0.5;
    const FrameStats stats = renderer.draw(camera, params);
    const Image reference = render_reference(volume, tf, camera);
    const ErrorMetrics e = compare_images(renderer.read_image(), reference);
    std::cout << "long volume " << pp.dims.x << "x6x7 at azimuth " << azimuth << ": " << stats.slices
              << " slices in " << stats.draw_calls << " draws, RMSE " << e.rmse << "\n";
    EXPECT_GT(covered_fraction(reference), 0.2);
    EXPECT_LE(e.rmse, 3e-3);
    if (azimuth == 90.0 && pp.dims.x > caps.max_array_texture_layers) {
      EXPECT_GE(stats.draw_calls, 2);
    }
  }
  EXPECT_TRUE(renderer.has_stack(0));
}

TEST(Slice2d, UnsupportedOptionsAreUsageErrors) {
  PhantomParams pp;
  pp.dims = {8, 8, 8};
  const Volume volume = make_gaussian_blob(pp);
  Context& context = test::shared_context(Backend::egl);
  Slice2dRenderer renderer(context);
  RenderParams params = slice2d_params();
  EXPECT_THROW(renderer.draw(test::view_camera(volume, 0, 0, 16), params), Error);
  renderer.set_volume(volume);
  renderer.set_transfer_function(test::constant_tf(kColor, 0.1, 1.0));
  params.preintegrated = true;
  try {
    renderer.draw(test::view_camera(volume, 0, 0, 16), params);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::usage);
  }
}

}  // namespace
}  // namespace lamina
