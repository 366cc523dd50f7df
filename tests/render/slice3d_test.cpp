// slice3d: backends, framebuffer formats, shading and MIP against the
// reference, volume placement, state reuse, errors and golden images.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <functional>
#include <tuple>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>

#include "lamina/common/error.h"
#include "lamina/reference/reference.h"
#include "render/render_test_support.h"
#include "lamina/render/slice3d/renderer.h"
#include "support/test_support.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/phantoms.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

Camera head_camera(const Volume& volume, int size = 96) {
  CameraParams cp;
  cp.azimuth = 30;
  cp.elevation = 15;
  cp.width = cp.height = size;
  return make_volume_camera(volume, cp);
}

TEST(Slice3d, OsmesaAndEglGiveTheSameImage) {
  const std::string path = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Volume volume = read_volume(path);
  const TransferFunction tf = *make_preset("ct-skin-bone", volume);
  const Camera camera = head_camera(volume);
  Context& osmesa = test::shared_context(Backend::osmesa);
  const Image a = test::render_gl(osmesa, volume, tf, camera);
  Context& egl = test::shared_context(Backend::egl);
  const Image b = test::render_gl(egl, volume, tf, camera);
  const ErrorMetrics e = compare_images(a, b);
  std::cout << "OSMesa (" << osmesa.gl_renderer() << ") vs EGL (" << egl.gl_renderer() << "): max abs difference "
            << e.max_abs << ", RMSE " << e.rmse << "\n";
  EXPECT_GT(covered_fraction(a), 0.2);
  // The same rasteriser gives the same bits; a GPU against llvmpipe differs in filtering precision.
  EXPECT_LE(e.max_abs, osmesa.gl_renderer() == egl.gl_renderer() ? 1e-6 : 2e-2);
}

TEST(Slice3d, FramebufferFormatsDifferOnlyByTheirPrecision) {
  const std::string path = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Volume volume = read_volume(path);
  const TransferFunction tf = *make_preset("ct-skin-bone", volume);
  const Camera camera = head_camera(volume);
  Context& context = test::shared_context(Backend::egl);
  auto renderer = make_renderer(RenderMode::slice3d, context);
  renderer->set_volume(volume);
  renderer->set_transfer_function(tf);
  RenderParams params;
  renderer->draw(camera, params);
  const Image full = renderer->read_image();
  for (auto [format, bound] : {std::pair{FramebufferFormat::rgba16f, 4e-3}, std::pair{FramebufferFormat::rgba8, 2e-2}}) {
    params.framebuffer = format;
    renderer->draw(camera, params);
    const ErrorMetrics e = compare_images(renderer->read_image(), full);
    std::cout << to_string(format) << " vs rgba32f: RMSE " << e.rmse << ", max " << e.max_abs << "\n";
    EXPECT_GT(e.max_abs, 0) << "the format was not used";
    EXPECT_LE(e.rmse, bound) << to_string(format);
  }
}

TEST(Slice3d, ShadingMatchesTheReference) {
  const std::string path = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Volume volume = read_volume(path);
  const TransferFunction tf = *make_preset("ct-skin-bone", volume);
  for (bool perspective : {false, true}) {
    CameraParams cp;
    cp.azimuth = 30;
    cp.elevation = 15;
    cp.perspective = perspective;
    cp.width = cp.height = 96;
    const Camera camera = make_volume_camera(volume, cp);
    ReferenceParams rp;
    rp.shading = true;
    const Image reference = render_reference(volume, tf, camera, rp);
    RenderParams params;
    params.shading = true;
    const Image image = test::render_gl(test::shared_context(Backend::egl), volume, tf, camera, params);
    const Image unshaded = test::render_gl(test::shared_context(Backend::egl), volume, tf, camera);
    const ErrorMetrics e = compare_images(image, reference);
    const double shading_effect = compare_images(unshaded, reference).rmse;
    std::cout << "shaded head" << (perspective ? " (perspective)" : "") << ": RMSE " << e.rmse << ", max "
              << e.max_abs << " (unshaded vs shaded reference: " << shading_effect << ")\n";
    const std::string dir = test::scratch_dir(std::string("shaded") + (perspective ? "-perspective" : ""));
    write_png(dir + "/slice3d.png", image, glm::vec3(0.0f));
    write_png(dir + "/reference.png", reference, glm::vec3(0.0f));
    EXPECT_LE(e.rmse, 2e-3);
    EXPECT_GT(shading_effect, 5 * e.rmse) << "shading changed too little to be tested";
  }
}

TEST(Slice3d, MipMatchesTheReference) {
  const std::string path = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Volume volume = read_volume(path);
  const TransferFunction tf = *make_preset("ct-skin-bone", volume);
  const Camera camera = head_camera(volume);
  ReferenceParams rp;
  rp.mip = true;
  const Image reference = render_reference(volume, tf, camera, rp);
  std::vector<double> rmse;
  for (double per_voxel : {1.0, 2.0, 4.0, 8.0}) {
    RenderParams params;
    params.mip = true;
    params.sample_distance = 1.5 / per_voxel;
    const Image image = test::render_gl(test::shared_context(Backend::egl), volume, tf, camera, params);
    const ErrorMetrics e = compare_images(image, reference);
    std::cout << "MIP head at " << per_voxel << " slices/voxel: RMSE " << e.rmse << ", max " << e.max_abs << "\n";
    rmse.push_back(e.rmse);
    if (per_voxel == 2.0) write_png(test::scratch_dir("mip") + "/slice3d.png", image, glm::vec3(0.0f));
  }
  write_png(test::scratch_dir("mip-reference") + "/reference.png", reference, glm::vec3(0.0f));
  EXPECT_GT(covered_fraction(reference), 0.2);
  // The sampled maximum approaches the ray's maximum from below as the planes get denser.
  EXPECT_LE(rmse[1], 6e-3);
  for (size_t i = 1; i < rmse.size(); ++i) EXPECT_LT(rmse[i], rmse[i - 1]);
}

// A volume placed with a rotation and a mirror (direction matrix) and an
// offset origin is drawn where the reference puts it.
TEST(Slice3d, DirectionMatrixAndOriginPlaceTheVolume) {
  const std::string path = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  Volume volume = read_volume(path);
  const glm::dmat3 rotation(glm::rotate(glm::dmat4(1.0), glm::radians(35.0), glm::normalize(glm::dvec3(1, 2, 0.5))));
  volume.direction = rotation * glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, -1, 0), glm::dvec3(0, 0, 1));
  volume.origin = {-40, 12, 7};
  const TransferFunction tf = *make_preset("ct-skin-bone", volume);
  const Camera camera = head_camera(volume);
  const Image reference = render_reference(volume, tf, camera);
  const Image image = test::render_gl(test::shared_context(Backend::egl), volume, tf, camera);
  const ErrorMetrics e = compare_images(image, reference);
  std::cout << "rotated, mirrored head: RMSE " << e.rmse << "\n";
  EXPECT_GT(covered_fraction(reference), 0.2);
  EXPECT_LE(e.rmse, 2e-3);
}

// Every stored type gives the data values back: a signed 16-bit field with
// its extreme values and a rescale renders like the same values as float.
TEST(Slice3d, EveryVoxelTypeReproducesTheDataValues) {
  PhantomParams pp;
  pp.dims = {20, 24, 18};
  const Volume blob = make_gaussian_blob(pp, 0.25);
  const std::vector<float> values = data_values(blob);
  TransferFunction tf;
  tf.colors = {ColorPoint{-1.0, {0.2, 0.4, 0.9}}, ColorPoint{1.0, {0.9, 0.5, 0.1}}};
  tf.opacities = {OpacityPoint{-1.0, 0.0}, OpacityPoint{1.0, 0.2}};
  tf.opacity_unit_distance = 1.0;
  CameraParams cp;
  cp.azimuth = 20;
  cp.elevation = 30;
  cp.width = cp.height = 64;
  const Camera camera = make_volume_camera(blob, cp);
  auto typed = [&](VoxelType type, double lo, double hi) {
    // data = slope * stored + intercept maps [lo, hi] onto [-1, 1].
    Volume v = blob;
    v.type = type;
    v.rescale_slope = 2.0 / (hi - lo);
    v.rescale_intercept = -1.0 - lo * v.rescale_slope;
    v.voxels.assign(size_t(v.voxel_count()) * voxel_size(type), 0);
    for (size_t i = 0; i < values.size(); ++i) {
      // The blob's values in [0, 1] become [-1, 1] in data values.
      const double stored = std::round(lo + (hi - lo) * values[i]);
      auto put = [&](auto s) { std::memcpy(v.voxels.data() + i * sizeof(s), &s, sizeof(s)); };
      switch (type) {
        case VoxelType::u8: put(uint8_t(stored)); break;
        case VoxelType::i8: put(int8_t(stored)); break;
        case VoxelType::u16: put(uint16_t(stored)); break;
        case VoxelType::i16: put(int16_t(stored)); break;
        case VoxelType::u32: put(uint32_t(stored)); break;
        case VoxelType::i32: put(int32_t(stored)); break;
        case VoxelType::f32: put(float(stored)); break;
      }
    }
    update_stored_range(v);
    return v;
  };
  Volume reference_values = blob;
  for (size_t i = 0; i < values.size(); ++i) {
    const float x = 2 * values[i] - 1;
    std::memcpy(reference_values.voxels.data() + i * 4, &x, 4);
  }
  update_stored_range(reference_values);
  const Image base = test::render_gl(test::shared_context(Backend::egl), reference_values, tf, camera);
  for (auto [type, lo, hi, bound] : {std::tuple{VoxelType::u8, 0.0, 255.0, 5e-3}, std::tuple{VoxelType::i8, -128.0, 127.0, 5e-3},
                                     std::tuple{VoxelType::u16, 0.0, 65535.0, 1e-4}, std::tuple{VoxelType::i16, -32768.0, 32767.0, 1e-4},
                                     std::tuple{VoxelType::i32, -1e6, 1e6, 1e-4}, std::tuple{VoxelType::u32, 0.0, 4e6, 1e-4}}) {
    const Volume v = typed(type, lo, hi);
    const ErrorMetrics e = compare_images(test::render_gl(test::shared_context(Backend::egl), v, tf, camera), base);
    std::cout << to_string(type) << " vs float: RMSE " << e.rmse << ", max " << e.max_abs << "\n";
    EXPECT_LE(e.max_abs, bound) << to_string(type);
  }
  EXPECT_GT(covered_fraction(base), 0.3);
}

TEST(Slice3d, StateIsReusedAndRebuiltOnlyOnChange) {
  PhantomParams pp;
  pp.dims = {24, 24, 24};
  const Volume volume = make_gaussian_blob(pp);
  TransferFunction tf = test::constant_tf({1, 1, 1}, 0.05, 1.0);
  CameraParams cp;
  cp.width = cp.height = 48;
  const Camera camera = make_volume_camera(volume, cp);
  Context& context = test::shared_context(Backend::egl);
  // One brick, no skipping: the plain proxy geometry, one draw call.
  Slice3dRenderer renderer(context, Slice3dOptions{.brick_size = 32});
  RenderParams plain;
  plain.skip_empty_space = plain.early_termination = false;
  renderer.set_volume(volume);
  renderer.set_transfer_function(tf);
  const FrameStats first = renderer.draw(camera, plain);
  const Image a = renderer.read_image();
  const GLuint texture = renderer.color_texture();
  renderer.set_transfer_function(tf);
  renderer.draw(camera, plain);
  EXPECT_EQ(compare_images(renderer.read_image(), a).max_abs, 0.0);
  EXPECT_EQ(renderer.color_texture(), texture) << "same size and format: the target is kept";
  tf.opacities[1].alpha = 0.5;
  tf.opacities[0].alpha = 0.5;
  renderer.set_transfer_function(tf);
  renderer.draw(camera, plain);
  EXPECT_GT(compare_images(renderer.read_image(), a).max_abs, 0.1) << "a changed transfer function was not used";
  EXPECT_EQ(first.slices, 2 * 24 - 1);
  EXPECT_EQ(first.draw_calls, 1);
  // An axis view of the lone box: every slab is a rectangle, two triangles.
  const int64_t per_slab = Slice3dOptions{}.planes_per_slab;
  EXPECT_EQ(first.slab_polygons, (first.slices + per_slab - 1) / per_slab);
  EXPECT_EQ(first.triangles, 2 * first.slab_polygons);
  EXPECT_EQ(first.polygon_vertices, 4 * first.slab_polygons);
}

TEST(Slice3d, FailuresAreGlErrorsNotCrashes) {
  Context& context = test::shared_context(Backend::egl);
  auto renderer = make_renderer(RenderMode::slice3d, context);
  CameraParams cp;
  PhantomParams pp;
  pp.dims = {8, 8, 8};
  EXPECT_EQ(test::error_kind([&] { renderer->draw(make_volume_camera(make_gaussian_blob(pp), cp), {}); }), int(ErrorKind::gl))
      << "draw() without a volume";
  const Volume small = make_gaussian_blob(pp);
  renderer->set_volume(small);
  renderer->set_transfer_function(test::constant_tf({1, 1, 1}, 0.1, 1.0));
  cp.width = context.capabilities().max_texture_size + 1;
  cp.height = 4;
  EXPECT_EQ(test::error_kind([&] { renderer->draw(make_volume_camera(small, cp), {}); }), int(ErrorKind::gl))
      << "a framebuffer beyond the GL limit";
  cp.width = 4;
  RenderParams params;
  params.slices = 10;
  params.sample_distance = 0.5;
  EXPECT_EQ(test::error_kind([&] { renderer->draw(make_volume_camera(small, cp), params); }), int(ErrorKind::usage));
  EXPECT_NO_THROW(renderer->draw(make_volume_camera(small, cp), {}));
}

TEST(ReferenceMode, RendersThroughTheSharedInterface) {
  PhantomParams pp;
  pp.dims = {16, 20, 12};
  const Volume volume = make_gaussian_blob(pp);
  const TransferFunction tf = test::constant_tf({0.8, 0.6, 0.4}, 0.1, 1.0);
  CameraParams cp;
  cp.azimuth = 15;
  cp.width = cp.height = 32;
  const Camera camera = make_volume_camera(volume, cp);
  Context& context = test::shared_context(Backend::egl);
  auto renderer = make_renderer(RenderMode::reference, context);
  EXPECT_EQ(renderer->mode(), RenderMode::reference);
  renderer->set_volume(volume);
  renderer->set_transfer_function(tf);
  renderer->draw(camera, {});
  const Image direct = render_reference(volume, tf, camera);
  EXPECT_EQ(compare_images(renderer->read_image(), direct).max_abs, 0.0);
  EXPECT_NE(renderer->color_texture(), 0u);
  // The GL image of the same scene is close: the two modes share every convention.
  EXPECT_LE(compare_images(test::render_gl(context, volume, tf, camera), direct).rmse, 2e-3);
}

// Golden PNGs, a second line of defence next to the reference comparisons:
// they catch a change of the picture the other tests are blind to (a flipped
// image, a wrong background). Regenerate on purpose with LAMINA_UPDATE_GOLDEN=1.
struct Golden {
  const char* name;
  const char* file;   // a file of data/, or "" for the phantom
  bool shading;
  bool mip;
  bool perspective;
};

class GoldenTest : public ::testing::TestWithParam<Golden> {};

TEST_P(GoldenTest, MatchesTheStoredPicture) {
  const Golden g = GetParam();
  Volume volume;
  TransferFunction tf;
  if (std::string(g.file).empty()) {
    PhantomParams pp;
    pp.dims = {40, 40, 40};
    volume = make_marschner_lobb(pp);
    tf = *make_preset("default", volume);
  } else {
    const std::string path = test::data_file(g.file);
    volume = read_volume(path);
    tf = *make_preset("ct-skin-bone", volume);
  }
  CameraParams cp;
  cp.azimuth = -40;
  cp.elevation = 20;
  cp.perspective = g.perspective;
  cp.width = cp.height = 128;
  RenderParams params;
  params.shading = g.shading;
  params.mip = g.mip;
  const Image image =
      test::render_gl(test::shared_context(Backend::egl), volume, tf, make_volume_camera(volume, cp), params);
  const glm::vec3 background(0.1f, 0.1f, 0.15f);
  const std::string golden = test::source_dir() + "/tests/data/golden/slice3d_" + g.name + ".png";
  if (std::getenv("LAMINA_UPDATE_GOLDEN")) {
    std::filesystem::create_directories(std::filesystem::path(golden).parent_path());
    write_png(golden, image, background);
    GTEST_SKIP() << "wrote " << golden;
  }
  ASSERT_TRUE(std::filesystem::exists(golden)) << golden << " is missing (LAMINA_UPDATE_GOLDEN=1 makes it)";
  // The same 8-bit encoding as the stored file, so only a change of the picture counts.
  const std::string written = test::scratch_dir(std::string("golden-") + g.name) + "/slice3d.png";
  write_png(written, image, background);
  const ErrorMetrics e = compare_images(read_png(written), read_png(golden));
  std::cout << "golden " << g.name << ": RMSE " << e.rmse << ", max " << e.max_abs << "\n";
  EXPECT_LE(e.rmse, 2.0 / 255) << "compare " << written << " with " << golden;
  EXPECT_LE(e.max_abs, 48.0 / 255);
}

INSTANTIATE_TEST_SUITE_P(Pictures, GoldenTest,
                         ::testing::Values(Golden{"head", "ct_head_vtk_headsq_64x64x93_i16.nrrd", false, false, false},
                                           Golden{"head_shaded", "ct_head_vtk_headsq_64x64x93_i16.nrrd", true, false, true},
                                           Golden{"head_mip", "ct_head_vtk_headsq_64x64x93_i16.nrrd", false, true, false},
                                           Golden{"marschner_lobb", "", false, false, true}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace lamina
