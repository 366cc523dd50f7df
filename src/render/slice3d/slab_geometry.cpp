#include "lamina/render/slice3d/slab_geometry.h"

#include <cmath>

namespace lamina {

// Whether any point of `box` can be inside the view frustum: false when all
// eight corners lie outside one clip plane (-w <= x, y, z <= w).
bool in_frustum(const glm::dmat4& view_projection, const Box& box) {
  glm::dvec4 clip[8];
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 p((c & 1) ? box.max.x : box.min.x, (c & 2) ? box.max.y : box.min.y,
                       (c & 4) ? box.max.z : box.min.z);
    clip[c] = view_projection * glm::dvec4(p, 1.0);
  }
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-1.0, 1.0}) {
      bool all_outside = true;
      for (const glm::dvec4& q : clip) all_outside = all_outside && side * q[axis] > q.w;
      if (all_outside) return false;
    }
  return true;
}

namespace {

// Window coordinates of a volume-frame point (w > 0: in front of the eye).
glm::dvec2 to_window(const glm::dmat4& view_projection, const glm::dvec3& p, int width, int height) {
  const glm::dvec4 c = view_projection * glm::dvec4(p, 1.0);
  return {(c.x / c.w * 0.5 + 0.5) * width, (c.y / c.w * 0.5 + 0.5) * height};
}

// Area of a convex window-space polygon inside [0, width] x [0, height]
// (Sutherland-Hodgman against the four sides, then the shoelace formula).
double area_in_viewport(std::vector<glm::dvec2> polygon, int width, int height) {
  for (int side = 0; side < 4 && !polygon.empty(); ++side) {
    const int axis = side / 2;
    const double limit = side % 2 ? double(axis ? height : width) : 0.0;
    auto inside = [&](const glm::dvec2& p) { return side % 2 ? p[axis] <= limit : p[axis] >= limit; };
    std::vector<glm::dvec2> out;
    for (size_t i = 0; i < polygon.size(); ++i) {
      const glm::dvec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
      if (inside(a)) out.push_back(a);
      if (inside(a) != inside(b)) out.push_back(a + (b - a) * ((limit - a[axis]) / (b[axis] - a[axis])));
    }
    polygon = std::move(out);
  }
  double twice = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const glm::dvec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    twice += a.x * b.y - a.y * b.x;
  }
  return 0.5 * std::abs(twice);
}

}  // namespace

// The samples a frame without skipping or termination takes: the whole
// box's cross-section with every plane, in pixels inside the viewport
// (exact but for the pixels on the polygons' edges).
double unskipped_samples(const SliceFrame& frame, int width, int height) {
  double total = 0;
  for (int64_t k = frame.lattice.first; k <= frame.lattice.last; ++k) {
    std::vector<glm::dvec2> window;
    for (const glm::dvec3& p : slice_polygon(frame.box, frame.lattice.plane(k)))
      window.push_back(to_window(frame.view_projection, p, width, height));
    total += area_in_viewport(std::move(window), width, height);
  }
  return total;
}

}  // namespace lamina
