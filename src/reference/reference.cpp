#include "lamina/reference/reference.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <optional>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/reference/ray_field.h"
#include "lamina/volume/gradient.h"

namespace lamina {

using namespace reference_detail;

namespace {

// Optical-depth error allowed per opacity unit distance, at a step of one voxel.
constexpr double kTolerance = 1e-5;

double smallest_spacing(const Volume& volume) {
  return std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
}

}  // namespace

double reference_step(const Volume& volume, const TransferFunction&) {
  // Transfer-function features are resolved by the breakpoint cuts and the
  // adaptive halving, so one voxel is enough: on the CT head with four
  // narrow opacity peaks, halving it changes the image by about 1e-6 RMSE
  // (tests/reference/reference_test.cpp).
  return smallest_spacing(volume);
}

Image render_reference(const Volume& volume, const TransferFunction& tf, const Camera& camera,
                       const ReferenceParams& params) {
  Image image(camera.width, camera.height);
  if (volume.voxel_count() == 0 || camera.width <= 0 || camera.height <= 0) return image;
  if (!params.ray_end.empty() && params.ray_end.size() != size_t(camera.width) * size_t(camera.height))
    throw_usage("ray_end", "holds " + std::to_string(params.ray_end.size()) + " depths for a " +
                               std::to_string(camera.width) + "x" + std::to_string(camera.height) + " image");

  RenderContext ctx;
  ctx.tf = &tf;
  ctx.params = params;
  ctx.grid = {volume.dims, 1.0 / volume.spacing};
  ctx.spacing = volume.spacing;
  ctx.box = volume.local_box();
  ctx.values = data_values(volume);
  const bool surface = params.surface.drawn() && !params.mip;
  const bool volume_drawn = !surface || params.surface.volume;
  ctx.cell_box = {0.5 * volume.spacing, (glm::dvec3(volume.dims) - 0.5) * volume.spacing};
  if ((params.shading || surface) && !params.mip) {
    ctx.gradients = central_difference_gradients(volume);
    ctx.gradient_threshold = gradient_threshold(volume);
  }
  ctx.unit_distance = opacity_unit_distance(tf, volume);
  // A step below 1/1000 voxel only costs time.
  const double voxel = smallest_spacing(volume);
  ctx.step = params.step > 0 ? std::max(params.step, 1e-3 * voxel) : reference_step(volume, tf);
  ctx.breakpoints = transfer_breakpoints(tf);
  ctx.transparent = transparent_ranges(tf);
  // The tolerance falls with the step squared, as the step's own error does,
  // so halving the step halves every resolution of the scheme.
  ctx.tolerance = kTolerance * (ctx.step / voxel) * (ctx.step / voxel) / ctx.unit_distance;

  // Rays are traced in the volume's frame, where the box is [0, dims * spacing]
  // and the gradients live.
  const Camera local = camera_in_volume_frame(camera, volume);
  parallel_for(
      0, camera.height,
      [&](int64_t y) {
        for (int x = 0; x < camera.width; ++x) {
          const Ray ray = camera_ray(local, x + 0.5, double(y) + 0.5);
          auto span = intersect_ray_box(ray, ctx.box);
          if (span && !params.ray_end.empty()) {
            // Depth along forward is dot(origin + t dir - eye, forward) in the
            // volume's frame too (its axes are orthonormal).
            const double depth = params.ray_end[size_t(y) * size_t(camera.width) + size_t(x)];
            const double t_end = (depth - glm::dot(ray.origin - local.eye, local.forward)) / glm::dot(ray.direction, local.forward);
            span->t_exit = std::min(span->t_exit, t_end);
            if (!(span->t_exit > span->t_enter)) span.reset();
          }
          if (!span) continue;
          std::optional<double> hit;
          if (surface) {
            if (const auto cells = intersect_ray_box(ray, ctx.cell_box)) hit = first_surface_crossing(ctx, ray, *cells);
            // A host's geometry in front of the surface hides it.
            if (hit && *hit >= span->t_exit) hit.reset();
            if (hit) span->t_exit = *hit;
          }
          glm::dvec4 c(0.0);
          if (volume_drawn && tf.categorical) {
            c = params.mip ? label_maximum(ctx, ray, *span) : label_emission_absorption(ctx, ray, *span);
          } else if (volume_drawn) {
            c = params.mip ? maximum_intensity(ctx, ray, *span) : emission_absorption(ctx, ray, *span);
          }
          if (hit) c += (1.0 - c.w) * surface_color(ctx, ray, *hit);
          image.at(x, int(y)) = glm::vec4(c);
        }
      },
      params.threads);
  return image;
}

}  // namespace lamina
