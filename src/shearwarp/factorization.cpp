#include "lamina/shearwarp/factorization.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <string>

#include "lamina/common/error.h"

namespace lamina {

namespace {

constexpr int kMostIntermediateSide = 16384;
constexpr int64_t kMostIntermediatePixels = int64_t(1) << 24;

glm::dvec3 box_corner(const glm::ivec3& dims, int c) {
  return {(c & 1) ? dims.x : 0, (c & 2) ? dims.y : 0, (c & 4) ? dims.z : 0};
}

// The principal axis of a perspective view: among the axes whose slab
// [0, dims] the eye is outside of (its planes then meet every ray through
// the box once), the one whose shallowest ray to a box corner is steepest.
int perspective_axis(const glm::dvec3& eye, const glm::ivec3& dims) {
  int best = -1;
  double best_slope = -1;
  for (int c = 0; c < 3; ++c) {
    if (eye[c] >= 0 && eye[c] <= dims[c]) continue;
    double slope = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 d = box_corner(dims, k) - eye;
      slope = std::min(slope, std::abs(d[c]) / glm::length(d));
    }
    if (slope > best_slope) {
      best_slope = slope;
      best = c;
    }
  }
  return best;
}

}  // namespace

double intermediate_pixel(double spacing, double sample_distance, double final_pixel, double smallest_spacing) {
  return std::max(std::min(spacing, sample_distance),
                  0.25 * final_pixel * std::min(1.0, sample_distance / smallest_spacing));
}

PlaneMap ShearWarpView::plane_map(double w) const {
  const AxisFrame& f = axes;
  if (perspective) {
    const double scale = (w - eye[f.w]) / (w_ref - eye[f.w]);
    return {scale, glm::dvec2(eye[f.u], eye[f.v]) * (1 - scale)};
  }
  const double t = (w - w_ref) / direction[f.w];
  return {1.0, glm::dvec2(direction[f.u], direction[f.v]) * t};
}

void ShearWarpView::pixel_ray(double a, double b, glm::dvec3& dir, double& stretch) const {
  glm::dvec3 d_obj = direction;
  if (perspective) {
    const glm::dvec2 q = pixel_point(a, b);
    d_obj[axes.u] = q.x - eye[axes.u];
    d_obj[axes.v] = q.y - eye[axes.v];
    d_obj[axes.w] = w_ref - eye[axes.w];
  }
  const glm::dvec3 world = d_obj * spacing;
  const double length = glm::length(world);
  dir = world / length;
  // Moving dw along w moves dw / |d_obj_w| times d_obj, world length |world| of each.
  stretch = dw * length / std::abs(d_obj[axes.w]);
}

ShearWarpView factorize_view(const Camera& camera, const Volume& volume, const FactorizeParams& params) {
  ShearWarpView view;
  view.dims = volume.dims;
  view.spacing = volume.spacing;
  view.perspective = camera.perspective;
  view.sample_distance = params.sample_distance;
  const glm::ivec3 n = volume.dims;
  const glm::dvec3 f = camera.forward / volume.spacing;  // object units per world unit along the view

  // Step 1: the principal axis, and which way the rays cross its planes.
  if (camera.perspective) {
    view.eye = camera.eye / volume.spacing;
    view.principal_axis = perspective_axis(view.eye, n);
    if (view.principal_axis < 0)
      throw_bad_input(volume.source,
                      "shear-warp cannot render this view: the eye is inside the volume's box (zoom out, or use "
                      "--mode slice3d)");
  } else {
    view.direction = f;
    const glm::dvec3 a = glm::abs(f);
    view.principal_axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
  }
  view.axes = axis_frame(view.principal_axis);
  const int w = view.axes.w;
  view.order = camera.perspective ? (view.eye[w] < 0 ? 1 : -1) : (f[w] > 0 ? 1 : -1);
  view.w_ref = view.order > 0 ? 0.0 : double(n[w]);

  // Step 2: the sample planes, d apart along the view.
  view.dw = params.sample_distance * std::abs(f[w]);
  view.first_plane = int64_t(std::ceil((0.0 - 0.5) / view.dw));
  view.last_plane = int64_t(std::floor((double(n[w]) - 0.5) / view.dw));

  // Step 3: the intermediate image: the box's corners mapped back to the
  // reference plane, its pixels as FactorizeParams::oversample says.
  glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (int k = 0; k < 8; ++k) {
    const glm::dvec3 p = box_corner(n, k);
    const PlaneMap m = view.plane_map(p[w]);
    const glm::dvec2 q = (glm::dvec2(p[view.axes.u], p[view.axes.v]) - m.shift) / m.scale;
    lo = glm::min(lo, q);
    hi = glm::max(hi, q);
  }
  double final_pixel = 2 * camera.half_height / camera.height;  // world units
  if (camera.perspective) {
    const glm::dvec3 center = volume.extent() * 0.5;
    const double radius = 0.5 * glm::length(volume.extent());
    const double nearest = std::max(glm::dot(center - camera.eye, camera.forward) - radius, 0.05 * radius);
    final_pixel *= nearest;
  }
  for (int k = 0; k < 2; ++k) {
    const double spacing = volume.spacing[k == 0 ? view.axes.u : view.axes.v];
    const double h = params.oversample > 0 ? final_pixel / params.oversample
                                           : intermediate_pixel(spacing, params.sample_distance, final_pixel,
                                                                glm::min(volume.spacing.x, glm::min(volume.spacing.y, volume.spacing.z)));
    view.pixel[k] = h / spacing;
  }
  // kWarpMargin pixels of margin on every side, which the box's rays never
  // reach: the warp's taps around any point outside the image read zeros.
  view.q0 = lo - double(kWarpMargin) * view.pixel;
  const glm::dvec2 size = glm::ceil((hi - lo) / view.pixel) + double(2 * kWarpMargin + 1);
  if (!(size.x <= kMostIntermediateSide && size.y <= kMostIntermediateSide &&
        size.x * size.y <= double(kMostIntermediatePixels)))
    throw_bad_input(volume.source, "shear-warp cannot render this view: its intermediate image would be " +
                                       std::to_string(int64_t(std::min(size.x, 1e9))) + "x" +
                                       std::to_string(int64_t(std::min(size.y, 1e9))) +
                                       " pixels (the eye is too close to the box; zoom out, or use --mode slice3d)");
  view.width = int(size.x);
  view.height = int(size.y);
  return view;
}

bool warp_source(const ShearWarpView& view, const Ray& ray, glm::dvec2& pixel) {
  const glm::dvec3 o = ray.origin / view.spacing, d = ray.direction / view.spacing;
  const int w = view.axes.w;
  if (d[w] == 0) return false;
  const double t = (view.w_ref - o[w]) / d[w];
  if (view.perspective && !(t > 0)) return false;
  const glm::dvec2 q(o[view.axes.u] + t * d[view.axes.u], o[view.axes.v] + t * d[view.axes.v]);
  pixel = (q - view.q0) / view.pixel;
  return true;
}

}  // namespace lamina
