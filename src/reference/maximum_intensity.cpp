// The reference's maximum intensity projection (docs/spec.md section 3) along
// one ray, for continuous and for categorical transfer functions.
#include <algorithm>
#include <limits>

#include "lamina/reference/ray_field.h"

namespace lamina::reference_detail {

// MIP (docs/spec.md section 3): the exact maximum of the trilinear field along the ray, found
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

}  // namespace lamina::reference_detail
