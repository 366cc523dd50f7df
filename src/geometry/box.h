// Axis-aligned boxes and rays, in double precision.
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <optional>

namespace lamina {

struct Box {
  glm::dvec3 min{0.0};
  glm::dvec3 max{0.0};

  glm::dvec3 center() const { return 0.5 * (min + max); }
  glm::dvec3 extent() const { return max - min; }
  // Radius of the bounding sphere (SPEC 4 sizes the camera with it).
  double radius() const { return 0.5 * glm::length(max - min); }
  bool contains(const glm::dvec3& p, double tolerance = 0) const {
    return p.x >= min.x - tolerance && p.y >= min.y - tolerance && p.z >= min.z - tolerance &&
           p.x <= max.x + tolerance && p.y <= max.y + tolerance && p.z <= max.z + tolerance;
  }
};

struct Ray {
  glm::dvec3 origin{0.0};
  glm::dvec3 direction{0.0, 0.0, -1.0};  // unit length
  glm::dvec3 at(double t) const { return origin + t * direction; }
};

// The parameter interval [t_enter, t_exit] where the ray is inside the box,
// clipped to t >= t_min; none when the ray misses. Exact slab test: a zero
// direction component is handled without dividing by zero.
struct RayInterval {
  double t_enter = 0;
  double t_exit = 0;
};
std::optional<RayInterval> intersect_ray_box(const Ray& ray, const Box& box, double t_min = 0.0);

}  // namespace lamina
