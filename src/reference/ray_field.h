// The scene as the reference renderer's rays see it (GL-free, double
// precision): the trilinear field of docs/spec.md section 1 on the volume's
// sample grid, the cell faces a ray crosses, the exact cubic the field is on
// each cell segment, and the per-ray integrals, one file each:
//   emission_absorption.cpp  the emission-absorption integral (and of labels)
//   maximum_intensity.cpp    MIP (and of labels)
//   surface.cpp              the first crossing of an isosurface
//   shading.cpp              the shaded colour at a point of a ray
//   reference.cpp            the scene set up once, then every pixel's ray
// Everything here lives in the volume's frame, where the box is
// [0, dims * spacing].
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "lamina/geometry/camera.h"
#include "lamina/reference/reference.h"

namespace lamina::reference_detail {

// One stencil of the trilinear reconstruction: the sample whose cell holds the
// point and the weights of its +x, +y, +z neighbours. One stencil serves every
// array laid out like the voxels (data values, gradients).
struct Stencil {
  size_t base = 0;
  size_t dx = 0, dy = 0, dz = 0;  // index offsets to the +x, +y, +z neighbours (0 on a 1-sample axis)
  double fx = 0, fy = 0, fz = 0;  // weights of those neighbours
};

// The volume's samples as docs/spec.md section 1 places them: cell-centred,
// the field clamped to the edge samples.
struct SampleGrid {
  glm::ivec3 dims{0};
  glm::dvec3 inv_spacing{1.0};

  Stencil stencil(const glm::dvec3& p) const {
    Stencil st;
    size_t index[3];
    double weight[3];
    for (int a = 0; a < 3; ++a) {
      // Continuous sample index: sample i sits at (i + 0.5) * spacing.
      const int n = dims[a];
      const double u = std::clamp(p[a] * inv_spacing[a] - 0.5, 0.0, double(n - 1));
      const int i = std::min(int(u), std::max(n - 2, 0));
      index[a] = size_t(i);
      weight[a] = u - i;
    }
    const size_t nx = size_t(dims.x), nxy = nx * size_t(dims.y);
    st.base = index[0] + nx * index[1] + nxy * index[2];
    st.dx = dims.x > 1 ? 1 : 0;
    st.dy = dims.y > 1 ? nx : 0;
    st.dz = dims.z > 1 ? nxy : 0;
    st.fx = weight[0];
    st.fy = weight[1];
    st.fz = weight[2];
    return st;
  }

  // V: the double-precision type of one element (double for float, dvec3 for vec3).
  template <typename V, typename T>
  static V blend(const T* v, const Stencil& st) {
    auto lerp = [](V a, V b, double f) { return a + (b - a) * f; };
    auto at = [&](size_t offset) { return V(v[st.base + offset]); };
    const V c00 = lerp(at(0), at(st.dx), st.fx);
    const V c10 = lerp(at(st.dy), at(st.dy + st.dx), st.fx);
    const V c01 = lerp(at(st.dz), at(st.dz + st.dx), st.fx);
    const V c11 = lerp(at(st.dz + st.dy), at(st.dz + st.dy + st.dx), st.fx);
    return lerp(lerp(c00, c10, st.fy), lerp(c01, c11, st.fy), st.fz);
  }

  // The range of the stencil's eight corners, which bounds the field in its cell.
  static ValueRange corner_range(const float* v, const Stencil& st) {
    const size_t offsets[8] = {0, st.dx, st.dy, st.dy + st.dx, st.dz, st.dz + st.dx, st.dz + st.dy, st.dz + st.dy + st.dx};
    ValueRange r{v[st.base], v[st.base]};
    for (size_t o : offsets) {
      r.min = std::min(r.min, double(v[st.base + o]));
      r.max = std::max(r.max, double(v[st.base + o]));
    }
    return r;
  }
};

// Ray parameters where a ray crosses the planes through the sample centres,
// i.e. the faces of the trilinear cells, in increasing order from t_start.
// Between two consecutive crossings the reconstructed field along the ray is
// one cubic polynomial (a trilinear function restricted to a line). With
// offset 0 the planes are the voxels' own faces, between which the nearest
// sample is one voxel.
class CellWalker {
 public:
  CellWalker(const Ray& ray, const glm::dvec3& spacing, double t_start, double offset = 0.5) : offset_(offset) {
    for (int a = 0; a < 3; ++a) {
      const double d = ray.direction[a];
      if (d == 0.0) continue;
      // Plane k sits at (k + offset) * spacing; start from the first one ahead of the ray.
      const double u = (ray.origin[a] + t_start * d) / spacing[a] - offset;
      plane_[a] = d > 0 ? std::floor(u) + 1 : std::ceil(u) - 1;
      step_[a] = d > 0 ? 1.0 : -1.0;
      origin_[a] = ray.origin[a];
      inv_direction_[a] = 1.0 / d;
      spacing_[a] = spacing[a];
      active_[a] = true;
    }
  }

  // The next crossing (infinity when the ray is parallel to every plane family).
  double peek() const {
    double t = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a)
      if (active_[a]) t = std::min(t, crossing(a));
    return t;
  }

  // Moves past every crossing at or before t.
  void advance_past(double t) {
    for (int a = 0; a < 3; ++a)
      while (active_[a] && crossing(a) <= t) plane_[a] += step_[a];
  }

 private:
  // Computed from the plane index, not accumulated, so it does not drift.
  double crossing(int a) const { return ((plane_[a] + offset_) * spacing_[a] - origin_[a]) * inv_direction_[a]; }

  double offset_ = 0.5;
  bool active_[3] = {false, false, false};
  double plane_[3] = {0, 0, 0};
  double step_[3] = {0, 0, 0};
  double origin_[3] = {0, 0, 0};
  double inv_direction_[3] = {0, 0, 0};
  double spacing_[3] = {1, 1, 1};
};

// Everything a ray reads, set up once per image by render_reference.
struct RenderContext {
  const TransferFunction* tf = nullptr;
  Box cell_box;  // the sample centres' box, where the isosurface's cells are
  ReferenceParams params;
  SampleGrid grid;
  glm::dvec3 spacing{1.0};
  Box box;
  std::vector<float> values;
  std::vector<glm::vec3> gradients;  // only with shading
  double gradient_threshold = 0;
  double unit_distance = 1;
  double step = 1;
  double tolerance = 0;  // allowed optical-depth error per unit length, at full transmittance
  std::vector<double> breakpoints;      // transfer_breakpoints(tf)
  std::vector<ValueRange> transparent;  // transparent_ranges(tf)

  double value_at(const glm::dvec3& p) const { return SampleGrid::blend<double>(values.data(), grid.stencil(p)); }
  glm::dvec3 gradient_at(const glm::dvec3& p) const {
    return SampleGrid::blend<glm::dvec3>(gradients.data(), grid.stencil(p));
  }
  // The nearest sample: the voxel whose box [i, i + 1) * spacing holds p.
  double nearest_value_at(const glm::dvec3& p) const {
    size_t index[3];
    for (int a = 0; a < 3; ++a) {
      const double u = std::floor(p[a] * grid.inv_spacing[a]);
      index[a] = size_t(std::clamp(u, 0.0, double(grid.dims[a] - 1)));
    }
    return values[index[0] + size_t(grid.dims.x) * (index[1] + size_t(grid.dims.y) * index[2])];
  }
  // The range of the field over the cell that contains p.
  ValueRange cell_range(const glm::dvec3& p) const { return SampleGrid::corner_range(values.data(), grid.stencil(p)); }
  // True when a(x) = 0 for every x in r.
  bool is_transparent(const ValueRange& r) const {
    auto it = std::upper_bound(transparent.begin(), transparent.end(), r.min,
                               [](double x, const ValueRange& range) { return x < range.min; });
    return it != transparent.begin() && r.max <= std::prev(it)->max;
  }
};

// The field along one cell segment [t0, t0 + h] of a ray: a trilinear
// function restricted to a line is a cubic, p(u) = c0 + c1 u + c2 u^2 + c3 u^3
// in u = (t - t0) / h, fitted exactly through its values at u = 0, 1/3, 2/3, 1.
struct SegmentCubic {
  double t0 = 0, h = 0;
  double c[4] = {0, 0, 0, 0};

  SegmentCubic(const RenderContext& ctx, const Ray& ray, double t0, double t1, double f0, double f1)
      : t0(t0), h(t1 - t0) {
    const double f[4] = {f0, ctx.value_at(ray.at(t0 + h / 3)), ctx.value_at(ray.at(t0 + 2 * h / 3)), f1};
    // Newton forward differences on x = 3u in {0, 1, 2, 3}:
    //   p = f0 + d1 x + d2 x (x - 1) / 2 + d3 x (x - 1) (x - 2) / 6, expanded in u.
    const double d1 = f[1] - f[0], d2 = f[2] - 2 * f[1] + f[0], d3 = f[3] - 3 * f[2] + 3 * f[1] - f[0];
    c[0] = f0;
    c[1] = 3 * (d1 - d2 / 2 + d3 / 3);
    c[2] = 9 * (d2 - d3) / 2;
    c[3] = 27 * d3 / 6;
  }
  double u_of(double t) const { return h > 0 ? (t - t0) / h : 0.0; }
  double at(double u) const { return c[0] + u * (c[1] + u * (c[2] + u * c[3])); }
  double slope(double u) const { return c[1] + u * (2 * c[2] + u * 3 * c[3]); }

  // Where p' = 0 inside (0, 1), increasing: the cuts that leave p monotone between them.
  int extrema(double u[2]) const {
    const double a = 3 * c[3], b = 2 * c[2], k = c[1];
    int n = 0;
    auto keep = [&](double r) {
      if (r > 0 && r < 1) u[n++] = r;
    };
    const double scale = std::abs(a) + std::abs(b) + std::abs(k);
    if (scale == 0) return 0;
    if (std::abs(a) <= 1e-12 * scale) {
      if (b != 0) keep(-k / b);
    } else {
      const double disc = b * b - 4 * a * k;
      if (disc < 0) return 0;
      // The cancellation-free pair of quadratic roots.
      const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
      keep(q / a);
      if (q != 0) keep(k / q);
    }
    if (n == 2 && u[0] > u[1]) std::swap(u[0], u[1]);
    return n;
  }

  // The u in [lo, hi] where p(u) = value, p monotone there and value between p(lo) and p(hi):
  // Newton steps, bisection where they leave the bracket.
  double solve(double value, double lo, double hi) const {
    const bool rising = at(hi) > at(lo);
    const double tolerance = 1e-14 * (std::abs(value) + std::abs(c[1]) + std::abs(c[2]) + std::abs(c[3]));
    double u = 0.5 * (lo + hi);
    for (int i = 0; i < 60; ++i) {
      const double r = at(u) - value;
      if (std::abs(r) <= tolerance) break;
      if ((r < 0) == rising) {
        lo = u;
      } else {
        hi = u;
      }
      const double d = slope(u);
      const double next = d != 0 ? u - r / d : 0.5 * (lo + hi);
      u = next >= lo && next <= hi ? next : 0.5 * (lo + hi);
    }
    return u;
  }
};

// The per-ray integrals, each over `span` of `ray` (in the volume's frame),
// returning premultiplied RGBA.

// emission_absorption.cpp: docs/spec.md section 3's integral, to the context's tolerance.
glm::dvec4 emission_absorption(const RenderContext& ctx, const Ray& ray, const RayInterval& span);
// emission_absorption.cpp: the same for a categorical transfer function (nearest-voxel labels).
glm::dvec4 label_emission_absorption(const RenderContext& ctx, const Ray& ray, const RayInterval& span);
// emission_absorption.cpp: the data values where the transfer function has a kink or a jump.
std::vector<double> transfer_breakpoints(const TransferFunction& tf);
// emission_absorption.cpp: the data-value ranges where the opacity is identically zero, sorted.
std::vector<ValueRange> transparent_ranges(const TransferFunction& tf);

// maximum_intensity.cpp: the transfer function at the exact maximum of the field along the ray.
glm::dvec4 maximum_intensity(const RenderContext& ctx, const Ray& ray, const RayInterval& span);
// maximum_intensity.cpp: the same for a label volume (the largest label the ray passes through).
glm::dvec4 label_maximum(const RenderContext& ctx, const Ray& ray, const RayInterval& span);

// surface.cpp: the ray parameter of the first crossing of an isovalue, if any.
std::optional<double> first_surface_crossing(const RenderContext& ctx, const Ray& ray, const RayInterval& span);

// shading.cpp: c(s) at point p, shaded with the headlight along -direction when the params ask.
glm::dvec3 sample_color(const RenderContext& ctx, double s, const glm::dvec3& p, const glm::dvec3& direction);
// shading.cpp: the opaque, shaded colour of the isosurface at ray parameter t.
glm::dvec4 surface_color(const RenderContext& ctx, const Ray& ray, double t);

}  // namespace lamina::reference_detail
