// The homogeneous box, whose image is known exactly (GL-free): shared by the
// render tests and the CPU renderers' tests.
#pragma once

#include <cmath>

#include "lamina/geometry/camera.h"
#include "lamina/image/image.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/phantoms.h"
#include "lamina/volume/volume.h"
#include "support/view_camera.h"

namespace lamina::test {

// A transfer function of constant colour and constant opacity `alpha` per `unit_distance`.
inline TransferFunction constant_tf(const glm::dvec3& rgb, double alpha, double unit_distance, double lo = -1e6,
                                    double hi = 1e6) {
  TransferFunction tf;
  tf.name = "constant";
  tf.colors = {ColorPoint{lo, rgb}, ColorPoint{hi, rgb}};
  tf.opacities = {OpacityPoint{lo, alpha}, OpacityPoint{hi, alpha}};
  tf.opacity_unit_distance = unit_distance;
  return tf;
}

// The exact image of a homogeneous box: per pixel the chord L of the pixel's
// ray through the box, A = 1 - (1 - a)^(L / d0), C = c A.
inline Image analytic_box_image(const Volume& volume, const Camera& world_camera, const glm::dvec3& rgb,
                                double alpha, double unit_distance) {
  const Camera camera = camera_in_volume_frame(world_camera, volume);
  Image image(camera.width, camera.height);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const Ray ray = camera_ray(camera, x + 0.5, y + 0.5);
      const auto hit = intersect_ray_box(ray, volume.local_box(), 0.0);
      if (!hit) continue;
      const double a = 1 - std::pow(1 - alpha, (hit->t_exit - hit->t_enter) / unit_distance);
      image.at(x, y) = glm::vec4(glm::vec3(rgb * a), float(a));
    }
  return image;
}

// A named view of the chord test's box (a test parameter).
struct BoxView {
  const char* name;
  double azimuth;
  double elevation;
  bool perspective;
  double zoom;
  bool along_axis = false;  // looks along an axis of the box
};

// The chord test of a mode: a homogeneous box of 30 x 44 x 25 voxels with
// spacing (1, 0.7, 1.6), colour `rgb` at opacity 0.03 per unit distance, seen
// from `view` in a `size`-pixel square image, and the box's exact image there.
struct ChordBoxScene {
  Volume volume;
  Camera camera;
  TransferFunction tf;
  Image expected;
};
inline ChordBoxScene chord_box_scene(const glm::dvec3& rgb, const BoxView& view, int size = 80) {
  PhantomParams pp;
  pp.dims = {30, 44, 25};
  pp.spacing = {1.0, 0.7, 1.6};
  ChordBoxScene scene;
  scene.volume = make_constant_box(pp, 1.0f);
  scene.camera = view_camera(scene.volume, view.azimuth, view.elevation, size, view.perspective, view.zoom);
  scene.tf = constant_tf(rgb, 0.03, 1.0);
  scene.expected = analytic_box_image(scene.volume, scene.camera, rgb, 0.03, 1.0);
  return scene;
}

}  // namespace lamina::test
