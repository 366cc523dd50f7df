// Shared by the render tests: one context per backend for the whole run,
// rendering helpers and the analytic box.
#pragma once

#include <cmath>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>

#include "lamina/gl/context.h"
#include "lamina/image/image.h"
#include "lamina/render/renderer.h"
#include "support/analytic_box.h"
#include "support/transfer_functions.h"
#include "support/view_camera.h"
#include "lamina/volume/phantoms.h"
#include "lamina/volume/volume.h"

namespace lamina::test {

// Created on first use and kept for the process (context creation costs tens
// of ms). Never destroyed: Mesa's own exit handlers run before static
// destructors would, and destroying a context after them frees twice.
inline Context& shared_context(Backend backend) {
  static Context* osmesa = nullptr;
  static Context* egl = nullptr;
  Context*& slot = backend == Backend::osmesa ? osmesa : egl;
  if (!slot) slot = create_offscreen_context(backend).release();
  slot->make_current();
  return *slot;
}

// The four ways slice3d composites a ray, for tests that must hold in each.
struct CompositingMode {
  const char* name;
  bool shading, preintegrated, mip;
  void apply(RenderParams& params) const {
    params.shading = shading;
    params.preintegrated = preintegrated;
    params.mip = mip;
  }
};
inline constexpr CompositingMode kCompositingModes[] = {{"post-classified", false, false, false},
                                                        {"pre-integrated", false, true, false},
                                                        {"shaded", true, false, false},
                                                        {"MIP", false, false, true}};

inline Image render_gl_mode(RenderMode mode, Context& context, const Volume& volume, const TransferFunction& tf,
                            const Camera& camera, const RenderParams& params = {}, FrameStats* stats = nullptr) {
  auto renderer = make_renderer(mode, context);
  renderer->set_volume(volume);
  renderer->set_transfer_function(tf);
  const FrameStats s = renderer->draw(camera, params);
  if (stats) *stats = s;
  return renderer->read_image();
}

inline Image render_gl(Context& context, const Volume& volume, const TransferFunction& tf, const Camera& camera,
                       const RenderParams& params = {}, FrameStats* stats = nullptr) {
  return render_gl_mode(RenderMode::slice3d, context, volume, tf, camera, params, stats);
}

// The Marschner-Lobb phantom on `dims` (uneven: no page or brick size used
// divides them) with spacing (1, 0.9, 1.2), stored as `type`: f32 as
// computed, u8, u16 and i16 quantised over [0, 255], [0, 65535] and
// [-3000, 3000].
inline Volume quantised_phantom(const glm::ivec3& dims, VoxelType type) {
  PhantomParams pp;
  pp.dims = dims;
  pp.spacing = {1.0, 0.9, 1.2};
  const Volume f = make_marschner_lobb(pp);
  if (type == VoxelType::f32) return f;
  Volume v = f;
  v.type = type;
  v.voxels.resize(size_t(f.voxel_count()) * voxel_size(type));
  const std::vector<float> values = data_values(f);
  const ValueRange r = data_range(f);
  for (size_t i = 0; i < values.size(); ++i) {
    const double unit = (values[i] - r.min) / r.width();
    if (type == VoxelType::u8) {
      v.voxels[i] = uint8_t(std::lround(255.0 * unit));
    } else {
      const uint16_t u = uint16_t(std::lround(65535.0 * unit));
      const int16_t s = int16_t(std::lround(-3000.0 + 6000.0 * unit));
      std::memcpy(v.voxels.data() + 2 * i, type == VoxelType::u16 ? static_cast<const void*>(&u) : &s, 2);
    }
  }
  update_stored_range(v);
  return v;
}

// Over the data range of `v`: transparent up to 40% of it (empty bricks),
// then opacity rising to `mid` at 62% and `top` at the maximum.
inline TransferFunction translucent_band_tf(const Volume& v, double mid, double top) {
  const ValueRange r = data_range(v);
  const auto at = [&](double t) { return r.min + t * r.width(); };
  TransferFunction tf;
  tf.name = "translucent";
  tf.colors = {ColorPoint{at(0), {0.2, 0.3, 0.9}}, ColorPoint{at(0.55), {0.9, 0.6, 0.2}}, ColorPoint{at(1), {1, 1, 0.8}}};
  tf.opacities = {OpacityPoint{at(0), 0.0}, OpacityPoint{at(0.4), 0.0}, OpacityPoint{at(0.62), mid},
                  OpacityPoint{at(1), top}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

}  // namespace lamina::test
