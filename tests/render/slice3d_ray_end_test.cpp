// slice3d's ray ends (RenderParams::ray_end_texture): a host's opaque
// surface at a per-pixel depth cuts each ray there. In a homogeneous box a
// ray composites 1 - exp(-tau L) over the length L it crosses, so a ray cut
// at depth D inside the box composites its stretch from the front face to D.
#include <glad/gl.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "lamina/gl/resources.h"
#include "render/render_test_support.h"
#include "lamina/render/slice3d/renderer.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/phantoms.h"

namespace lamina {
namespace {

constexpr int kSize = 64;
constexpr double kAlpha = 0.05;  // opacity per unit distance

// A kSize x kSize R32F texture, row 0 at the bottom: depth(x, y).
template <typename DepthOf>
Texture depth_texture(DepthOf depth_of) {
  std::vector<float> depths(size_t(kSize) * kSize);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) depths[size_t(y) * kSize + x] = float(depth_of(x, y));
  Texture texture = create_texture();
  glBindTexture(GL_TEXTURE_2D, texture.id());
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, kSize, kSize, 0, GL_RED, GL_FLOAT, depths.data());
  set_texture_sampling(GL_TEXTURE_2D, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, 0);
  check_gl("uploading the test's ray ends");
  return texture;
}

struct RayEndScene {
  Volume volume = make_constant_box({.dims = {32, 32, 32}}, 1.0f);
  TransferFunction tf = test::constant_tf(glm::dvec3(1.0), kAlpha, 1.0);
  double tau = extinction(kAlpha, 1.0);
};

// Looking down -z at the box [0, 32]^3: its front face lies at depth
// eye.z - 32 along the view, its back face at eye.z.
TEST(Slice3dRayEnd, AHomogeneousBoxCompositesOnlyTheStretchBeforeTheSurface) {
  Context& context = test::shared_context(Backend::osmesa);
  const RayEndScene scene;
  for (const bool perspective : {false, true}) {
    SCOPED_TRACE(perspective ? "perspective" : "orthographic");
    const Camera camera = test::view_camera(scene.volume, 0, 0, kSize, perspective, 1.6);
    const double front = camera.eye.z - 32.0;
    // Left half: a surface 8 units into the box; right half: none (+inf).
    const Texture ends = depth_texture([&](int x, int) {
      return x < kSize / 2 ? front + 8.0 : std::numeric_limits<double>::infinity();
    });
    Slice3dRenderer renderer(context);
    renderer.set_volume(scene.volume);
    renderer.set_transfer_function(scene.tf);
    RenderParams params;
    params.ray_end_texture = ends.id();
    renderer.draw(camera, params);
    const Image image = renderer.read_image();
    for (const auto& [x, y] : {std::pair{kSize / 4, kSize / 2}, std::pair{3 * kSize / 4, kSize / 2}}) {
      // The pixel centre's ray (y down from the top), and how far it runs inside the box before its end.
      const Ray ray = camera_ray(camera, x + 0.5, y + 0.5);
      const double cos_theta = glm::dot(ray.direction, camera.forward);
      const double end_depth = x < kSize / 2 ? front + 8.0 : camera.eye.z;
      const double length = (end_depth - front) / cos_theta;
      const double expected = 1.0 - std::exp(-scene.tau * length);
      EXPECT_NEAR(image.at(x, y).w, expected, 2e-4) << "pixel (" << x << ", " << y << ")";
    }
  }
}

TEST(Slice3dRayEnd, ASurfaceBehindTheVolumeChangesNothingAndOneInFrontHidesIt) {
  Context& context = test::shared_context(Backend::osmesa);
  const RayEndScene scene;
  const Camera camera = test::view_camera(scene.volume, 30, 20, kSize);
  Slice3dRenderer renderer(context);
  renderer.set_volume(scene.volume);
  renderer.set_transfer_function(scene.tf);
  renderer.draw(camera, {});
  const Image open = renderer.read_image();

  const double radius = 0.5 * glm::length(scene.volume.extent());
  const double centre_depth = glm::dot(scene.volume.extent() * 0.5 - camera.eye, camera.forward);
  const Texture behind = depth_texture([&](int, int) { return centre_depth + radius; });
  RenderParams params;
  params.ray_end_texture = behind.id();
  renderer.draw(camera, params);
  const ErrorMetrics same = compare_images(renderer.read_image(), open);
  EXPECT_LE(same.max_abs, 1e-6);

  const Texture in_front = depth_texture([&](int, int) { return centre_depth - radius; });
  params.ray_end_texture = in_front.id();
  renderer.draw(camera, params);
  const Image hidden = renderer.read_image();
  float largest = 0;
  for (const glm::vec4& p : hidden.pixels) largest = std::max(largest, p.w);
  EXPECT_EQ(largest, 0.0f);
  EXPECT_GT(covered_fraction(open), 0.3);
}

}  // namespace
}  // namespace lamina
