// The reference's emission-absorption integral (docs/spec.md section 3) along
// one ray, for continuous and for categorical transfer functions.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "lamina/reference/ray_field.h"

namespace lamina::reference_detail {

namespace {

// Transmittance below which the rest of the ray cannot change a channel by more than this.
constexpr double kOpaque = 1e-9;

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

// Emission-absorption along one ray (docs/spec.md section 3).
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

}  // namespace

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
std::vector<ValueRange> transparent_ranges(const TransferFunction& tf) {
  const std::vector<OpacityPoint>& p = tf.opacities;
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (p.empty()) return {{-inf, inf}};
  std::vector<ValueRange> ranges;
  auto add = [&](double lo, double hi) {
    if (!ranges.empty() && ranges.back().max >= lo) {
      ranges.back().max = std::max(ranges.back().max, hi);
    } else {
      ranges.push_back({lo, hi});
    }
  };
  if (p.front().alpha == 0) add(-inf, p.front().x);
  for (size_t i = 0; i + 1 < p.size(); ++i)
    if (p[i].alpha == 0 && p[i + 1].alpha == 0) add(p[i].x, p[i + 1].x);
  if (p.back().alpha == 0) add(p.back().x, inf);
  return ranges;
}

glm::dvec4 emission_absorption(const RenderContext& ctx, const Ray& ray, const RayInterval& span) {
  return EmissionAbsorption(ctx, ray).integrate(span);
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

}  // namespace lamina::reference_detail
