// The reference's colours at a point of a ray: the transfer function's, lit
// by the headlight (docs/spec.md section 3, "Shading"), and the isosurface's.
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "lamina/reference/ray_field.h"

namespace lamina::reference_detail {

// c(s), shaded per docs/spec.md section 3 with the headlight along -direction, at point p.
glm::dvec3 sample_color(const RenderContext& ctx, double s, const glm::dvec3& p, const glm::dvec3& direction) {
  const glm::dvec3 c = color_at(*ctx.tf, s);
  if (!ctx.params.shading) return c;
  const ShadingParams& sp = ctx.params.shading_params;
  const glm::dvec3 g = ctx.gradient_at(p);
  const double length = glm::length(g);
  if (length < ctx.gradient_threshold) return c * (sp.ambient + sp.diffuse);
  // n = -g / |g|, l = -direction: n.l = g.direction / |g|.
  const double n_dot_l = std::max(0.0, glm::dot(g, direction) / length);
  return c * (sp.ambient + sp.diffuse * n_dot_l) + glm::dvec3(sp.specular * std::pow(n_dot_l, sp.shininess));
}

// The surface's premultiplied colour at ray parameter t: opaque, lit by the
// headlight along -direction on both sides (shade_surface), the normal from
// the trilinear gradient as the volume's shading takes it.
glm::dvec4 surface_color(const RenderContext& ctx, const Ray& ray, double t) {
  const SurfaceStyle& style = ctx.params.surface;
  const glm::dvec3 g = ctx.gradient_at(ray.at(t));
  const double length = glm::length(g);
  if (length < ctx.gradient_threshold || length == 0)
    return {style.color * (ctx.params.shading_params.ambient + ctx.params.shading_params.diffuse), 1.0};
  return {shade_surface(style.color, glm::dot(g, ray.direction) / length, ctx.params.shading_params), 1.0};
}

}  // namespace lamina::reference_detail
