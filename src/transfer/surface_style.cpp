#include "lamina/transfer/surface_style.h"

#include <cmath>
#include <sstream>

#include "lamina/common/error.h"

namespace lamina {

glm::dvec3 shade_surface(const glm::dvec3& color, double n_dot_l, const ShadingParams& shading) {
  const double d = std::abs(n_dot_l);
  return color * (shading.ambient + shading.diffuse * d) + glm::dvec3(shading.specular * std::pow(d, shading.shininess));
}

void check_surface_style(const SurfaceStyle& style, const Volume& volume) {
  for (int c = 0; c < 3; ++c)
    if (!(style.color[c] >= 0 && style.color[c] <= 1)) throw_usage("--iso-color", "expected R,G,B in 0..1");
  if (!style.volume && !style.drawn()) throw_usage("--mode", "surface needs --iso V");
  const ValueRange range = data_range(volume);
  for (const double v : style.isovalues) {
    if (!std::isfinite(v)) throw_usage("--iso", "isovalues must be finite");
    // The equal-value rule (>= is inside) leaves no surface at the maximum itself.
    if (!(v > range.min && v <= range.max)) {
      std::ostringstream problem;
      problem << "isovalue " << v << " is outside the data range " << range.min << ".." << range.max
              << " (no surface crosses it)";
      throw_bad_input(volume.source, problem.str());
    }
  }
}

}  // namespace lamina
