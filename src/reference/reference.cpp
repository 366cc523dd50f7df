#include "lamina/reference/reference.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <optional>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/volume/gradient.h"

namespace lamina {

namespace {

// Transmittance below which the rest of the ray cannot change a channel by more than this.
constexpr double kOpaque = 1e-9;
// Optical-depth error allowed per opacity unit distance, at a step of one voxel.
constexpr double kTolerance = 1e-5;

// The trilinear reconstruction of SPEC 1 in the volume's frame: cell-centred
// samples, clamped to the edge samples. One stencil serves every array laid
// out like the voxels (data values, gradients).
struct Stencil {
  size_t base = 0;
  size_t dx = 0, dy = 0, dz = 0;  // index offsets to the +x, +y, +z neighbours (0 on a 1-sample axis)
  double fx = 0, fy = 0, fz = 0;  // weights of those neighbours
};

struct Lattice {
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

// The data values where the transfer function has a kink or a jump: its
// points and their midpoints. Between two of them a(x) and c(x) are smooth.
std::vector<double> transfer_breakpoints(const TransferFunction& tf) {
  std::vector<double> x;
  auto add = [&](const auto& points) {
    for (size_t i = 0; i < points.size(); ++i) {
      x.push_back(points[i].x);
      if (i + 1 < points.size()) x.push_back(points[i].x + points[i].midpoint * (points[i + 1].x - points[i].x));
    }
  };
  add(tf.opacities);
  add(tf.colors);
  std::sort(x.begin(), x.end());
  x.erase(std::unique(x.begin(), x.end()), x.end());
  return x;
}

// The data-value intervals where the opacity is identically zero (between two
// zero-opacity points whatever the shape, and beyond a zero end point), sorted.
std::vector<ValueRange> transparent_runs(const TransferFunction& tf) {
  const std::vector<OpacityPoint>& p = tf.opacities;
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (p.empty()) return {{-inf, inf}};
  std::vector<ValueRange> runs;
  auto add = [&](double lo, double hi) {
    if (!runs.empty() && runs.back().max >= lo) {
      runs.back().max = std::max(runs.back().max, hi);
    } else {
      runs.push_back({lo, hi});
    }
  };
  if (p.front().alpha == 0) add(-inf, p.front().x);
  for (size_t i = 0; i + 1 < p.size(); ++i)
    if (p[i].alpha == 0 && p[i + 1].alpha == 0) add(p[i].x, p[i + 1].x);
  if (p.back().alpha == 0) add(p.back().x, inf);
  return runs;
}

struct RenderContext {
  const TransferFunction* tf = nullptr;
  Box lattice_box;  // the sample centres' box, where the isosurface's cells are
  ReferenceParams params;
  Lattice lattice;
  glm::dvec3 spacing{1.0};
  Box box;
  std::vector<float> values;
  std::vector<glm::vec3> gradients;  // only with shading
  double gradient_threshold = 0;
  double unit_distance = 1;
  double step = 1;
  double tolerance = 0;  // allowed optical-depth error per unit length, at full transmittance
  std::vector<double> breakpoints;
  std::vector<ValueRange> transparent;  // transparent_runs(tf)

  double value_at(const glm::dvec3& p) const { return Lattice::blend<double>(values.data(), lattice.stencil(p)); }
  // The nearest sample: the voxel whose box [i, i + 1) * spacing holds p.
  double nearest_value_at(const glm::dvec3& p) const {
    size_t index[3];
    for (int a = 0; a < 3; ++a) {
      const double u = std::floor(p[a] * lattice.inv_spacing[a]);
      index[a] = size_t(std::clamp(u, 0.0, double(lattice.dims[a] - 1)));
    }
    return values[index[0] + size_t(lattice.dims.x) * (index[1] + size_t(lattice.dims.y) * index[2])];
  }
  // The range of the field over the cell that contains p.
  ValueRange cell_range(const glm::dvec3& p) const { return Lattice::corner_range(values.data(), lattice.stencil(p)); }
  // True when a(x) = 0 for every x in r.
  bool is_transparent(const ValueRange& r) const {
    auto it = std::upper_bound(transparent.begin(), transparent.end(), r.min,
                               [](double x, const ValueRange& run) { return x < run.min; });
    return it != transparent.begin() && r.max <= std::prev(it)->max;
  }
};

// c(s), shaded per SPEC 3 with the headlight along -direction, at point p.
glm::dvec3 sample_color(const RenderContext& ctx, double s, const glm::dvec3& p, const glm::dvec3& direction) {
  const glm::dvec3 c = color_at(*ctx.tf, s);
  if (!ctx.params.shading) return c;
  const ShadingParams& sp = ctx.params.shading_params;
  const glm::dvec3 g = Lattice::blend<glm::dvec3>(ctx.gradients.data(), ctx.lattice.stencil(p));
  const double length = glm::length(g);
  if (length < ctx.gradient_threshold) return c * (sp.ambient + sp.diffuse);
  // n = -g / |g|, l = -direction: n.l = g.direction / |g|.
  const double n_dot_l = std::max(0.0, glm::dot(g, direction) / length);
  return c * (sp.ambient + sp.diffuse * n_dot_l) + glm::dvec3(sp.specular * std::pow(n_dot_l, sp.shininess));
}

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

// (1 - e^-x) / x - e^-x: the weight of the colour's linear part over a slab of
// constant extinction and optical depth x (series below 1e-3, where the closed form cancels).
double linear_color_weight(double x) {
  if (x < 1e-3) return x * (0.5 - x * (1.0 / 3.0 - x * 0.125));
  return -std::expm1(-x) / x - std::exp(-x);
}

// One end of a piece of a ray: where, the field and the extinction there,
// and the (shaded) colour once a piece that is not transparent needs it.
struct PieceEnd {
  double t = 0;
  double s = 0;
  double tau = 0;
  bool has_color = false;
  glm::dvec3 color{0.0};
};

// Emission-absorption along one ray (SPEC 3).
//
// The ray is cut at every cell face (between faces the field is one exact
// cubic, SegmentCubic), where that cubic turns, every `step`, and exactly
// where the field crosses a transfer-function breakpoint, so on each piece
// the field is monotone and tau(s(t)) smooth; cells whose eight corners all
// map to zero opacity are skipped whole. A piece's optical depth is
// Simpson's rule on tau at its ends and midpoint; pieces are halved while
// the midpoint and trapezoid estimates disagree by more than the tolerance
// (steep transfer functions), while the colour at the midpoint is off the
// line between the ends' colours, or while a thick piece's extinction and
// colour both change (the colour weighting below assumes a constant extinction).
// With optical depth x and the colour linear between the ends:
//   A_piece = 1 - e^-x,
//   C_piece = c0 (1 - e^-x) + (c1 - c0) ((1 - e^-x) / x - e^-x),
// composited front to back. The tolerance shrinks with the step squared, so
// the whole error does: halving the default step changes images by ~1e-6 RMSE.
class EmissionAbsorption {
 public:
  EmissionAbsorption(const RenderContext& ctx, const Ray& ray) : ctx_(ctx), ray_(ray) {}

  glm::dvec4 integrate(const RayInterval& span) {
    const double length = span.t_exit - span.t_enter;
    if (!(length > 0)) return glm::dvec4(0.0);
    const double steps = std::ceil(length / ctx_.step);
    const double dt = length / steps;  // equal steps that end exactly at the exit: no leakage
    const std::vector<double>& bp = ctx_.breakpoints;

    PieceEnd front = end_at(span.t_enter, ctx_.value_at(ray_.at(span.t_enter)));
    CellWalker walker(ray_, ctx_.spacing, span.t_enter);
    double k = 1;  // index of the next step boundary
    double next_step = steps > 1 ? span.t_enter + dt : span.t_exit;
    auto advance_step = [&] {
      ++k;
      next_step = k < steps ? span.t_enter + k * dt : span.t_exit;
    };
    bool front_stale = false;  // front.s and front.tau not evaluated (after skipped cells)
    while (front.t < span.t_exit && !opaque()) {
      const double t1 = std::clamp(walker.peek(), front.t, span.t_exit);
      walker.advance_past(t1);
      // Empty space: a cell whose corners all map to zero opacity adds nothing.
      if (ctx_.is_transparent(ctx_.cell_range(ray_.at(0.5 * (front.t + t1))))) {
        front = PieceEnd{t1};
        front_stale = true;
        while (next_step <= t1 && next_step < span.t_exit) advance_step();
        continue;
      }
      if (front_stale) {
        front = end_at(front.t, ctx_.value_at(ray_.at(front.t)));
        front_stale = false;
      }
      const double s1 = ctx_.value_at(ray_.at(t1));
      const SegmentCubic p(ctx_, ray_, front.t, t1, front.s, s1);

      // Monotone runs of the cubic, between its turning points.
      double cuts[3];
      const int turns = p.extrema(cuts);
      cuts[turns] = 1.0;
      double u_lo = 0;
      for (int r = 0; r <= turns && !opaque(); ++r) {
        const double u_hi = cuts[r];
        const double s_lo = front.s, s_hi = r == turns ? s1 : p.at(u_hi);
        const double t_hi = r == turns ? t1 : p.t0 + u_hi * p.h;
        // Breakpoints strictly between the run's end values, visited in ray order.
        const bool rising = s_hi > s_lo;
        const auto first = std::upper_bound(bp.begin(), bp.end(), std::min(s_lo, s_hi));
        const ptrdiff_t count = std::lower_bound(first, bp.end(), std::max(s_lo, s_hi)) - first;
        for (ptrdiff_t i = 0; !opaque();) {
          const double x = i < count ? (rising ? first[i] : first[count - 1 - i]) : 0.0;
          const double t_bp = i < count ? p.t0 + p.solve(x, u_lo, u_hi) * p.h : INFINITY;
          if (t_bp <= next_step && t_bp < t_hi) {
            piece(p, front, end_at(t_bp, x), 0);
            ++i;
          } else if (next_step < t_hi) {
            piece(p, front, end_at(next_step, p.at(p.u_of(next_step))), 0);
            advance_step();
          } else {
            break;
          }
        }
        piece(p, front, end_at(t_hi, s_hi), 0);
        u_lo = u_hi;
      }
      // A step boundary that coincides with a cell face or the exit.
      if (next_step <= front.t && front.t < span.t_exit) advance_step();
    }
    return {color_, 1.0 - transmittance_};
  }

 private:
  static constexpr int kMaxDepth = 12;

  bool opaque() const { return transmittance_ <= kOpaque; }

  PieceEnd end_at(double t, double s) const { return {t, s, extinction(opacity_at(*ctx_.tf, s), ctx_.unit_distance)}; }

  const glm::dvec3& color_of(PieceEnd& e) const {
    if (!e.has_color) {
      e.color = sample_color(ctx_, e.s, ray_.at(e.t), ray_.direction);
      e.has_color = true;
    }
    return e.color;
  }

  // Integrates the piece from `front` to `back` (halving it where needed) and moves `front` to `back`.
  void piece(const SegmentCubic& p, PieceEnd& front, PieceEnd back, int depth) {
    const double h = back.t - front.t;
    if (h > 0 && !opaque()) {
      const double t_mid = 0.5 * (front.t + back.t);
      const double s_mid = p.at(p.u_of(t_mid));
      const double tau_mid = extinction(opacity_at(*ctx_.tf, s_mid), ctx_.unit_distance);
      if (front.tau > 0 || back.tau > 0 || tau_mid > 0) {
        const double trapezoid = 0.5 * (front.tau + back.tau) * h, midpoint = tau_mid * h;
        const glm::dvec3& c0 = color_of(front);
        const glm::dvec3& c1 = color_of(back);
        PieceEnd mid{t_mid, s_mid, tau_mid};
        const glm::dvec3& c_mid = color_of(mid);
        // What an error in this piece can change in the pixel scales with the transmittance.
        const double allowed = ctx_.tolerance * h / transmittance_;
        auto largest = [](const glm::dvec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); };
        const bool steep = std::abs(trapezoid - midpoint) > allowed;
        const bool color_bends = largest(c_mid - 0.5 * (c0 + c1)) * std::max(midpoint, trapezoid) > allowed;
        const bool thick_and_changing = largest(c1 - c0) * std::abs(back.tau - front.tau) * h > allowed;
        if (depth < kMaxDepth && (steep || color_bends || thick_and_changing)) {
          piece(p, front, std::move(mid), depth + 1);
          piece(p, front, std::move(back), depth + 1);
          return;
        }
        const double x = (trapezoid + 2 * midpoint) / 3;  // Simpson
        color_ += transmittance_ * (c0 * -std::expm1(-x) + (c1 - c0) * linear_color_weight(x));
        transmittance_ *= std::exp(-x);
      }
    }
    front = std::move(back);
  }

  const RenderContext& ctx_;
  const Ray& ray_;
  glm::dvec3 color_{0.0};
  double transmittance_ = 1.0;
};

// SPEC 3 MIP: the exact maximum of the trilinear field along the ray, found
// per cell segment at the ends and turning points of its cubic, then the
// transfer function at it.
glm::dvec4 maximum_intensity(const RenderContext& ctx, const Ray& ray, const RayInterval& span) {
  CellWalker walker(ray, ctx.spacing, span.t_enter);
  double t0 = span.t_enter;
  double f0 = ctx.value_at(ray.at(t0));
  double m = f0;
  while (t0 < span.t_exit) {
    const double t1 = std::clamp(walker.peek(), t0, span.t_exit);
    walker.advance_past(t1);
    // A cell whose corners are all below the maximum so far cannot raise it.
    if (ctx.cell_range(ray.at(0.5 * (t0 + t1))).max <= m) {
      t0 = t1;
      f0 = ctx.value_at(ray.at(t1));
      continue;
    }
    const double f1 = ctx.value_at(ray.at(t1));
    const SegmentCubic p(ctx, ray, t0, t1, f0, f1);
    m = std::max(m, f1);
    double turns[2];
    for (int i = 0, n = p.extrema(turns); i < n; ++i) m = std::max(m, ctx.value_at(ray.at(t0 + turns[i] * p.h)));
    t0 = t1;
    f0 = f1;
  }
  const double alpha = opacity_at(*ctx.tf, m);
  return {color_at(*ctx.tf, m) * alpha, alpha};
}

// Categorical transfer functions (docs/spec.md section 2, categorical presets): the field is the
// nearest voxel's label, constant between voxel faces, so each piece of the
// ray between two faces has one extinction and is integrated exactly; with
// shading the colour still varies along it (the normal does), so the piece
// is cut into quarter steps with the colour linear on each.
glm::dvec4 label_emission_absorption(const RenderContext& ctx, const Ray& ray, const RayInterval& span) {
  CellWalker walker(ray, ctx.spacing, span.t_enter, 0.0);
  glm::dvec3 color{0.0};
  double transmittance = 1.0;
  for (double t0 = span.t_enter; t0 < span.t_exit && transmittance > kOpaque;) {
    const double t1 = std::clamp(walker.peek(), t0, span.t_exit);
    walker.advance_past(t1);
    const double h = t1 - t0;
    if (h <= 0) continue;
    const double label = ctx.nearest_value_at(ray.at(0.5 * (t0 + t1)));
    const double tau = extinction(opacity_at(*ctx.tf, label), ctx.unit_distance);
    if (tau > 0) {
      const int pieces = ctx.params.shading ? int(std::ceil(h / (0.25 * ctx.step))) : 1;
      const double dt = h / pieces, x = tau * dt;
      glm::dvec3 c0 = sample_color(ctx, label, ray.at(t0), ray.direction);
      for (int i = 1; i <= pieces; ++i) {
        const glm::dvec3 c1 = pieces == 1 ? c0 : sample_color(ctx, label, ray.at(t0 + i * dt), ray.direction);
        color += transmittance * (c0 * -std::expm1(-x) + (c1 - c0) * linear_color_weight(x));
        transmittance *= std::exp(-x);
        c0 = c1;
      }
    }
    t0 = t1;
  }
  return {color, 1.0 - transmittance};
}

// MIP of a label volume: the largest label a ray passes through.
glm::dvec4 label_maximum(const RenderContext& ctx, const Ray& ray, const RayInterval& span) {
  CellWalker walker(ray, ctx.spacing, span.t_enter, 0.0);
  double m = -std::numeric_limits<double>::infinity();
  for (double t0 = span.t_enter; t0 < span.t_exit;) {
    const double t1 = std::clamp(walker.peek(), t0, span.t_exit);
    walker.advance_past(t1);
    if (t1 > t0) m = std::max(m, ctx.nearest_value_at(ray.at(0.5 * (t0 + t1))));
    t0 = t1;
  }
  const double alpha = opacity_at(*ctx.tf, m);
  return {color_at(*ctx.tf, m) * alpha, alpha};
}

// The isosurface (docs/spec.md section 3, "Isosurfaces"): the first t in
// `span` where the trilinear field along the ray passes from one side of an
// isovalue to the other (inside: s >= v), inside the box of sample centres,
// where the cells are. Per cell segment the field is one cubic; on each of its
// monotone runs a crossing is a change of side between the run's ends, and
// the root is solved on the cubic to double precision. Cells whose corner
// range holds no isovalue are passed over.
std::optional<double> first_surface_crossing(const RenderContext& ctx, const Ray& ray, const RayInterval& span) {
  const std::vector<double>& levels = ctx.params.surface.isovalues;
  auto crosses = [&](const ValueRange& r) {
    for (const double v : levels)
      if (r.min < v && v <= r.max) return true;
    return false;
  };
  CellWalker walker(ray, ctx.spacing, span.t_enter);
  double t0 = span.t_enter;
  double f0 = ctx.value_at(ray.at(t0));
  while (t0 < span.t_exit) {
    const double t1 = std::clamp(walker.peek(), t0, span.t_exit);
    walker.advance_past(t1);
    const double f1 = ctx.value_at(ray.at(t1));
    if (t1 > t0 && crosses(ctx.cell_range(ray.at(0.5 * (t0 + t1))))) {
      const SegmentCubic p(ctx, ray, t0, t1, f0, f1);
      double cuts[3];
      const int turns = p.extrema(cuts);
      cuts[turns] = 1.0;
      double u_lo = 0, s_lo = f0;
      for (int r = 0; r <= turns; ++r) {
        const double u_hi = cuts[r], s_hi = r == turns ? f1 : p.at(u_hi);
        double first = INFINITY;
        for (const double v : levels)
          if ((s_lo >= v) != (s_hi >= v)) first = std::min(first, p.solve(v, u_lo, u_hi));
        if (first < INFINITY) return p.t0 + first * p.h;
        u_lo = u_hi;
        s_lo = s_hi;
      }
    }
    t0 = t1;
    f0 = f1;
  }
  return std::nullopt;
}

// The surface's premultiplied colour at ray parameter t: opaque, lit by the
// headlight along -direction on both sides (shade_surface), the normal from
// the trilinear gradient as the volume's shading takes it.
glm::dvec4 surface_color(const RenderContext& ctx, const Ray& ray, double t) {
  const SurfaceStyle& style = ctx.params.surface;
  const glm::dvec3 g = Lattice::blend<glm::dvec3>(ctx.gradients.data(), ctx.lattice.stencil(ray.at(t)));
  const double length = glm::length(g);
  if (length < ctx.gradient_threshold || length == 0)
    return {style.color * (ctx.params.shading_params.ambient + ctx.params.shading_params.diffuse), 1.0};
  return {shade_surface(style.color, glm::dot(g, ray.direction) / length, ctx.params.shading_params), 1.0};
}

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
  ctx.lattice = {volume.dims, 1.0 / volume.spacing};
  ctx.spacing = volume.spacing;
  ctx.box = volume.local_box();
  ctx.values = data_values(volume);
  const bool surface = params.surface.drawn() && !params.mip;
  const bool volume_drawn = !surface || params.surface.volume;
  ctx.lattice_box = {0.5 * volume.spacing, (glm::dvec3(volume.dims) - 0.5) * volume.spacing};
  if ((params.shading || surface) && !params.mip) {
    ctx.gradients = central_difference_gradients(volume);
    ctx.gradient_threshold = gradient_threshold(volume);
  }
  ctx.unit_distance = opacity_unit_distance(tf, volume);
  // A step below 1/1000 voxel only costs time.
  const double voxel = smallest_spacing(volume);
  ctx.step = params.step > 0 ? std::max(params.step, 1e-3 * voxel) : reference_step(volume, tf);
  ctx.breakpoints = transfer_breakpoints(tf);
  ctx.transparent = transparent_runs(tf);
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
            if (const auto cells = intersect_ray_box(ray, ctx.lattice_box)) hit = first_surface_crossing(ctx, ray, *cells);
            // A host's geometry in front of the surface hides it.
            if (hit && *hit >= span->t_exit) hit.reset();
            if (hit) span->t_exit = *hit;
          }
          glm::dvec4 c(0.0);
          if (volume_drawn && tf.categorical) {
            c = params.mip ? label_maximum(ctx, ray, *span) : label_emission_absorption(ctx, ray, *span);
          } else if (volume_drawn) {
            c = params.mip ? maximum_intensity(ctx, ray, *span) : EmissionAbsorption(ctx, ray).integrate(*span);
          }
          if (hit) c += (1.0 - c.w) * surface_color(ctx, ray, *hit);
          image.at(x, int(y)) = glm::vec4(c);
        }
      },
      params.threads);
  return image;
}

}  // namespace lamina
