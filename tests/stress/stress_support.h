// Shared by the stress tests: random views of small volumes, with the camera
// outside the box, on its surface and inside it.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>

#include "lamina/geometry/camera.h"
#include "lamina/gl/context.h"
#include "lamina/image/image.h"
#include "lamina/render/renderer.h"
#include "lamina/volume/phantoms.h"
#include "lamina/volume/volume.h"

namespace lamina::test {

// One offscreen context for the whole run, never destroyed (Mesa's exit
// handlers run before static destructors would; see tests/render).
inline Context& stress_context() {
  static Context* context = create_offscreen_context().release();
  context->make_current();
  return *context;
}

// One slice3d frame of `volume`.
inline Image render_slice3d(const Volume& volume, const TransferFunction& tf, const Camera& camera,
                            const RenderParams& params = {}, FrameStats* stats = nullptr) {
  auto renderer = make_renderer(RenderMode::slice3d, stress_context());
  renderer->set_volume(volume);
  renderer->set_transfer_function(tf);
  const FrameStats s = renderer->draw(camera, params);
  if (stats) *stats = s;
  return renderer->read_image();
}

inline constexpr double kSin15 = 0.25881904510252074;

enum class EyePlace { outside, surface, inside };

struct RandomView {
  CameraParams params;
  EyePlace place = EyePlace::outside;
};

// Distance from the box centre to its surface along the unit direction `u`.
inline double centre_to_surface(const Box& box, const glm::dvec3& u) {
  const glm::dvec3 half = 0.5 * box.extent();
  double t = INFINITY;
  for (int a = 0; a < 3; ++a)
    if (u[a] != 0) t = std::min(t, half[a] / std::abs(u[a]));
  return t;
}

// A random SPEC 4 view of `volume`: a third orthographic at zooms 0.25..4, the
// rest perspective with the eye outside, exactly on the surface or inside the box.
inline RandomView random_view(const Volume& volume, std::mt19937_64& rng, int width, int height) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  RandomView v;
  v.params.width = width;
  v.params.height = height;
  v.params.azimuth = -180 + 360 * unit(rng);
  v.params.elevation = -90 + 180 * unit(rng);
  const double kind = unit(rng);
  if (kind < 1.0 / 3) {
    v.params.zoom = std::pow(2.0, -2 + 4 * unit(rng));
    return v;
  }
  v.params.perspective = true;
  // Eye distance from the centre is R / sin(15 deg) / zoom (SPEC 4); the eye
  // direction comes from the camera the angles give.
  const Camera probe = make_volume_camera(volume, v.params);
  const Box box = volume.local_box();
  const glm::dvec3 to_eye = -camera_in_volume_frame(probe, volume).forward;
  const double surface = centre_to_surface(box, to_eye);
  const double radius = box.radius();
  double distance = 0;
  if (kind < 0.6) {
    v.place = EyePlace::outside;
    distance = surface * (1.05 + 3 * unit(rng));
  } else if (kind < 0.75) {
    v.place = EyePlace::surface;
    distance = surface;
  } else {
    v.place = EyePlace::inside;
    distance = surface * (0.02 + 0.9 * unit(rng));
  }
  v.params.zoom = radius / kSin15 / distance;
  return v;
}

// A small volume of random dims 5..17 per axis and anisotropic spacing 0.3..3.
inline Volume random_small_volume(std::mt19937_64& rng, const std::string& phantom) {
  std::uniform_int_distribution<int> dim(5, 17);
  std::uniform_real_distribution<double> spacing(0.3, 3.0);
  PhantomParams p;
  p.dims = {dim(rng), dim(rng), dim(rng)};
  p.spacing = {spacing(rng), spacing(rng), spacing(rng)};
  return make_phantom(phantom, p);
}

}  // namespace lamina::test
