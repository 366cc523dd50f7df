#include "lamina/geometry/slabs.h"

#include <algorithm>
#include <cmath>
#include <glm/vec2.hpp>
#include <tuple>

namespace lamina {

namespace {

// Convex hull of 2D points (Andrew's monotone chain), counter-clockwise;
// collinear points dropped.
std::vector<glm::dvec2> convex_hull(std::vector<glm::dvec2> points) {
  std::sort(points.begin(), points.end(),
            [](const glm::dvec2& a, const glm::dvec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return {};
  auto cross = [](const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<glm::dvec2> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i > 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i - 1]) <= 0) --k;
    hull[k++] = points[i - 1];
  }
  hull.resize(k - 1);
  if (hull.size() < 3) return {};
  return hull;
}

}  // namespace

std::vector<glm::dvec3> slab_cover_polygon(const Box& box, const SliceLattice& lattice, int64_t first, int64_t last,
                                           const ViewRays& rays, double margin) {
  if (first > last) return {};
  const Box grown{box.min - margin, box.max + margin};
  const glm::dvec3 n = lattice.normal;
  const double front = lattice.offset(first), back = lattice.offset(last);
  // The corners of grown box ∩ slab: its cross-sections with the two bounding
  // planes and the box corners between them.
  std::vector<glm::dvec3> corners = slice_polygon(grown, lattice.plane(first));
  if (last > first) {
    const std::vector<glm::dvec3> far = slice_polygon(grown, lattice.plane(last));
    corners.insert(corners.end(), far.begin(), far.end());
  }
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 p((c & 1) ? grown.max.x : grown.min.x, (c & 2) ? grown.max.y : grown.min.y,
                       (c & 4) ? grown.max.z : grown.min.z);
    const double o = glm::dot(n, p);
    if (o > front && o < back) corners.push_back(p);
  }
  // Project onto plane `first` and take the hull in a basis of the plane.
  const glm::dvec3 helper = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 u = glm::normalize(glm::cross(n, helper)), v = glm::cross(n, u);
  std::vector<glm::dvec2> flat;
  flat.reserve(corners.size());
  for (const glm::dvec3& p : corners) {
    // The eye is in front of plane `first`, so every point of the slab is beyond it: s in (0, 1].
    const glm::dvec3 q = rays.perspective
                             ? rays.eye + (front - glm::dot(n, rays.eye)) / glm::dot(n, p - rays.eye) * (p - rays.eye)
                             : p - (glm::dot(n, p) - front) * n;
    flat.emplace_back(glm::dot(q, u), glm::dot(q, v));
  }
  std::vector<glm::dvec3> polygon;
  for (const glm::dvec2& h : convex_hull(std::move(flat))) polygon.push_back(h.x * u + h.y * v + front * n);
  return polygon;
}

}  // namespace lamina
