#include "geometry/slabs.h"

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

// Distance in cells along one axis from the eye's cell (or, for an eye at
// infinity, the index counted along the direction) to cells [lo, hi).
struct AxisRank {
  bool perspective = false;
  int eye_cell = 0;  // -1 below the grid, `cells` above it
  double direction = 0;
  int cells = 0;

  int operator()(int lo, int hi) const {
    if (perspective) return std::max({0, lo - eye_cell, eye_cell - (hi - 1)});
    if (direction > 0) return lo;
    if (direction < 0) return cells - hi;
    return 0;
  }
};

AxisRank axis_rank(const BrickGrid& grid, int axis, const ViewRays& rays) {
  AxisRank r;
  r.perspective = rays.perspective;
  r.direction = rays.direction[axis];
  r.cells = grid.bricks[axis];
  int cell = -1;
  while (cell < r.cells && grid.line(axis, cell + 1) <= rays.eye[axis]) ++cell;
  r.eye_cell = cell;
  return r;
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

std::vector<BrickBox> merge_brick_rows(const BrickGrid& grid, const std::vector<uint8_t>& occupied, int axis) {
  std::vector<BrickBox> rows;
  if (occupied.size() != size_t(grid.count()) || axis < 0 || axis > 2) return rows;
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  auto is_occupied = [&](glm::ivec3 brick) { return occupied[size_t(grid.index(brick.x, brick.y, brick.z))] != 0; };
  for (int k = 0; k < grid.bricks[c]; ++k)
    for (int j = 0; j < grid.bricks[b]; ++j)
      for (int i = 0; i < grid.bricks[axis];) {
        glm::ivec3 brick;
        brick[axis] = i;
        brick[b] = j;
        brick[c] = k;
        if (!is_occupied(brick)) {
          ++i;
          continue;
        }
        BrickBox row{brick, brick + 1};
        for (glm::ivec3 next = brick; ++next[axis] < grid.bricks[axis] && is_occupied(next);) row.hi[axis] = next[axis] + 1;
        i = row.hi[axis];
        rows.push_back(row);
      }
  return rows;
}

void sort_rows_front_to_back(const BrickGrid& grid, std::vector<BrickBox>& rows, const ViewRays& rays, int axis) {
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  const AxisRank along = axis_rank(grid, axis, rays), across_b = axis_rank(grid, b, rays),
                 across_c = axis_rank(grid, c, rays);
  auto key = [&](const BrickBox& r) {
    return std::make_pair(across_b(r.lo[b], r.hi[b]) + across_c(r.lo[c], r.hi[c]), along(r.lo[axis], r.hi[axis]));
  };
  std::stable_sort(rows.begin(), rows.end(), [&](const BrickBox& p, const BrickBox& q) { return key(p) < key(q); });
}

int row_axis(const glm::dvec3& image_right) {
  const glm::dvec3 a = glm::abs(image_right);
  return a.x >= a.y && a.x >= a.z ? 0 : a.y >= a.z ? 1 : 2;
}

}  // namespace lamina
