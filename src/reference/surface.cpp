// The reference's opaque isosurface: where a ray first crosses an isovalue
// of the trilinear field.
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "lamina/reference/ray_field.h"

namespace lamina::reference_detail {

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

}  // namespace lamina::reference_detail
