#include "lamina/geometry/screen_rect.h"

#include <algorithm>
#include <cmath>

namespace lamina {

glm::ivec4 screen_rect(const Camera& c, const Box& box, double margin) {
  const glm::ivec4 all(0, 0, c.width, c.height);
  const double focal = 0.5 * c.height / c.half_height;
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 corner((i & 1) ? box.max.x + margin : box.min.x - margin,
                            (i & 2) ? box.max.y + margin : box.min.y - margin,
                            (i & 4) ? box.max.z + margin : box.min.z - margin);
    const glm::dvec3 v = corner - c.eye;
    const double z = glm::dot(c.forward, v);
    if (c.perspective && z <= 1e-9) return all;
    const double scale = c.perspective ? focal / z : focal;
    const glm::dvec2 p = glm::dvec2(0.5 * c.width, 0.5 * c.height) +
                         scale * glm::dvec2(glm::dot(c.right, v), glm::dot(c.up, v));
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const int x0 = std::clamp(int(std::floor(lo.x)) - 1, 0, c.width), y0 = std::clamp(int(std::floor(lo.y)) - 1, 0, c.height);
  const int x1 = std::clamp(int(std::ceil(hi.x)) + 1, 0, c.width), y1 = std::clamp(int(std::ceil(hi.y)) + 1, 0, c.height);
  return {x0, y0, x1 - x0, y1 - y0};
}

bool is_empty(const glm::ivec4& r) { return r.z <= 0 || r.w <= 0; }
glm::ivec4 rect_union(const glm::ivec4& a, const glm::ivec4& b) {
  if (is_empty(a)) return b;
  if (is_empty(b)) return a;
  const glm::ivec2 lo = glm::min(glm::ivec2(a.x, a.y), glm::ivec2(b.x, b.y));
  const glm::ivec2 hi = glm::max(glm::ivec2(a.x + a.z, a.y + a.w), glm::ivec2(b.x + b.z, b.y + b.w));
  return {lo, hi - lo};
}
glm::ivec4 rect_intersection(const glm::ivec4& a, const glm::ivec4& b) {
  const glm::ivec2 lo = glm::max(glm::ivec2(a.x, a.y), glm::ivec2(b.x, b.y));
  const glm::ivec2 hi = glm::min(glm::ivec2(a.x + a.z, a.y + a.w), glm::ivec2(b.x + b.z, b.y + b.w));
  return {lo, glm::max(hi - lo, glm::ivec2(0))};
}

}  // namespace lamina
