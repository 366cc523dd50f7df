#include "geometry/bricks.h"

#include <algorithm>
#include <cmath>

#include "common/parallel.h"

namespace lamina {

namespace {

// The range of dot(n, p) over a box.
void range_along(const Box& box, const glm::dvec3& n, double& lo, double& hi) {
  lo = hi = 0;
  for (int a = 0; a < 3; ++a) {
    const double p = n[a] * box.min[a], q = n[a] * box.max[a];
    lo += std::min(p, q);
    hi += std::max(p, q);
  }
}

// A length that sizes the tolerances, the same for every box of the grid so
// that shared nodes are snapped alike.
double grid_scale(const BrickGrid& grid) {
  const glm::dvec3 far = grid.node(grid.bricks.x, grid.bricks.y, grid.bricks.z);
  return std::max({far.x, far.y, far.z, glm::length(far), 1e-300});
}

}  // namespace

double BrickGrid::line(int axis, int i) const {
  return double(std::min(int64_t(i) * brick_size, int64_t(dims[axis]))) * spacing[axis];
}

BrickGrid make_brick_grid(const glm::ivec3& dims, const glm::dvec3& spacing, int brick_size) {
  BrickGrid grid;
  grid.dims = glm::max(dims, glm::ivec3(0));
  grid.spacing = spacing;
  grid.brick_size = std::max(brick_size, 1);
  grid.bricks = (grid.dims + grid.brick_size - 1) / grid.brick_size;
  return grid;
}

std::vector<BrickRange> brick_ranges(const BrickGrid& grid, const std::vector<float>& values) {
  std::vector<BrickRange> ranges(size_t(grid.count()));
  if (values.size() != size_t(int64_t(grid.dims.x) * grid.dims.y * grid.dims.z)) return ranges;
  const int b = grid.brick_size;
  const glm::ivec3 d = grid.dims;
  // Brick z-layers in parallel; each brick reads its voxels and a one-voxel border.
  parallel_for(0, grid.bricks.z, [&](int64_t bk) {
    for (int bj = 0; bj < grid.bricks.y; ++bj)
      for (int bi = 0; bi < grid.bricks.x; ++bi) {
        const glm::ivec3 brick(bi, bj, int(bk));
        const glm::ivec3 lo = glm::max(brick * b - 1, glm::ivec3(0));
        const glm::ivec3 hi = glm::min((brick + 1) * b, d - 1);
        float mn = INFINITY, mx = -INFINITY;
        for (int k = lo.z; k <= hi.z; ++k)
          for (int j = lo.y; j <= hi.y; ++j) {
            const float* row = values.data() + size_t(int64_t(d.x) * (j + int64_t(d.y) * k));
            for (int i = lo.x; i <= hi.x; ++i) {
              mn = std::min(mn, row[i]);
              mx = std::max(mx, row[i]);
            }
          }
        ranges[size_t(grid.index(bi, bj, int(bk)))] = {mn, mx};
      }
  });
  return ranges;
}

std::vector<BrickRange> dilate_brick_ranges(const BrickGrid& grid, const std::vector<BrickRange>& ranges,
                                            const glm::ivec3& reach_lo, const glm::ivec3& reach_hi) {
  std::vector<BrickRange> out(ranges.size());
  if (ranges.size() != size_t(grid.count())) return out;
  const glm::ivec3 lo = glm::clamp(reach_lo, -1, 0), hi = glm::clamp(reach_hi, 0, 1);
  for (int k = 0; k < grid.bricks.z; ++k)
    for (int j = 0; j < grid.bricks.y; ++j)
      for (int i = 0; i < grid.bricks.x; ++i) {
        BrickRange r{INFINITY, -INFINITY};
        for (int dk = std::max(k + lo.z, 0); dk <= std::min(k + hi.z, grid.bricks.z - 1); ++dk)
          for (int dj = std::max(j + lo.y, 0); dj <= std::min(j + hi.y, grid.bricks.y - 1); ++dj)
            for (int di = std::max(i + lo.x, 0); di <= std::min(i + hi.x, grid.bricks.x - 1); ++di) {
              const BrickRange& n = ranges[size_t(grid.index(di, dj, dk))];
              r.lo = std::min(r.lo, n.lo);
              r.hi = std::max(r.hi, n.hi);
            }
        out[size_t(grid.index(i, j, k))] = r;
      }
  return out;
}

Box brick_box_bounds(const BrickGrid& grid, const BrickBox& box) {
  return Box{grid.node(box.lo.x, box.lo.y, box.lo.z), grid.node(box.hi.x, box.hi.y, box.hi.z)};
}

std::vector<BrickBox> merge_bricks(const BrickGrid& grid, const std::vector<uint8_t>& occupied) {
  std::vector<BrickBox> boxes;
  if (occupied.size() != size_t(grid.count())) return boxes;
  std::vector<uint8_t> free = occupied;  // occupied and not yet in a box
  auto is_free = [&](int i, int j, int k) { return free[size_t(grid.index(i, j, k))] != 0; };
  const glm::ivec3 n = grid.bricks;
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        if (!is_free(i, j, k)) continue;
        BrickBox box{{i, j, k}, {i + 1, j + 1, k + 1}};
        while (box.hi.x < n.x && is_free(box.hi.x, j, k)) ++box.hi.x;
        auto row_free = [&](int y, int z) {
          for (int x = box.lo.x; x < box.hi.x; ++x)
            if (!is_free(x, y, z)) return false;
          return true;
        };
        while (box.hi.y < n.y && row_free(box.hi.y, k)) ++box.hi.y;
        auto layer_free = [&](int z) {
          for (int y = box.lo.y; y < box.hi.y; ++y)
            if (!row_free(y, z)) return false;
          return true;
        };
        while (box.hi.z < n.z && layer_free(box.hi.z)) ++box.hi.z;
        for (int z = box.lo.z; z < box.hi.z; ++z)
          for (int y = box.lo.y; y < box.hi.y; ++y)
            for (int x = box.lo.x; x < box.hi.x; ++x) free[size_t(grid.index(x, y, z))] = 0;
        boxes.push_back(box);
      }
  return boxes;
}

BoxEdgeMarks mark_box_edges(const BrickGrid& grid, const std::vector<BrickBox>& boxes) {
  BoxEdgeMarks edges;
  edges.nodes = grid.bricks + 1;
  edges.marks.assign(size_t(int64_t(edges.nodes.x) * edges.nodes.y * edges.nodes.z), 0);
  for (const BrickBox& box : boxes)
    for (int a = 0; a < 3; ++a) {
      // The four edges along axis a: the other two axes at lo or hi.
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      for (int corner = 0; corner < 4; ++corner) {
        glm::ivec3 node = box.lo;
        node[b] = (corner & 1) ? box.hi[b] : box.lo[b];
        node[c] = (corner & 2) ? box.hi[c] : box.lo[c];
        for (node[a] = box.lo[a]; node[a] < box.hi[a]; ++node[a])
          edges.marks[size_t(node.x + int64_t(edges.nodes.x) * (node.y + int64_t(edges.nodes.y) * node.z))] |=
              uint8_t(1 << a);
      }
    }
  return edges;
}

std::vector<glm::dvec3> brick_slice_polygon(const BrickGrid& grid, const BrickBox& box, const Plane& plane,
                                            bool* intermediate) {
  return brick_slice_polygon(grid, box, plane, nullptr, intermediate);
}

std::vector<glm::dvec3> brick_slice_polygon(const BrickGrid& grid, const BrickBox& box, const Plane& plane,
                                            const BoxEdgeMarks* edges, bool* intermediate) {
  if (intermediate) *intermediate = false;
  const glm::dvec3 n = plane.normal;
  const double scale = grid_scale(grid);
  const double on_plane = 1e-12 * (scale + std::abs(plane.offset));
  // Signed distance of grid node (i, j, k), snapped to 0 within rounding;
  // the same expression for every box, so a shared node gets the same value.
  auto dist = [&](int i, int j, int k) {
    const double s = glm::dot(n, grid.node(i, j, k)) - plane.offset;
    return std::abs(s) <= on_plane ? 0.0 : s;
  };
  bool below = false, above = false;
  for (int c = 0; c < 8; ++c) {
    const double s = dist((c & 1) ? box.hi.x : box.lo.x, (c & 2) ? box.hi.y : box.lo.y, (c & 4) ? box.hi.z : box.lo.z);
    if (!std::isfinite(s)) return {};
    below |= s < 0;
    above |= s > 0;
  }
  // Crossing the box, or lying on its far face (the box is wholly before the
  // plane); on its near face the box beyond the plane's other side owns it.
  if (!below) return {};

  std::vector<glm::dvec3> points;
  const glm::ivec3 lo = box.lo, hi = box.hi;
  auto on_boundary = [&](int axis, int v) { return v == lo[axis] || v == hi[axis]; };
  // Whether a marked cell edge ends at `node`: it then lies on an edge of a box.
  auto touches_marked_edge = [&](const glm::ivec3& node) {
    for (int a = 0; a < 3; ++a) {
      if (node[a] < edges->nodes[a] - 1 && edges->marked(node, a)) return true;
      glm::ivec3 previous = node;
      --previous[a];
      if (previous[a] >= 0 && edges->marked(previous, a)) return true;
    }
    return false;
  };
  for (int k = lo.z; k <= hi.z; ++k)
    for (int j = lo.y; j <= hi.y; ++j)
      for (int i = lo.x; i <= hi.x; ++i) {
        const bool jk = on_boundary(1, j) || on_boundary(2, k);
        if (!jk && !on_boundary(0, i)) {
          i = hi.x - 1;  // interior nodes: jump to the far x face
          continue;
        }
        const glm::ivec3 node(i, j, k);
        const double d0 = dist(i, j, k);
        // On a face-coincident plane the face's inner nodes are inside the
        // polygon: only those on the box's edges are vertices.
        const int on_faces = int(on_boundary(0, i)) + int(on_boundary(1, j)) + int(on_boundary(2, k));
        if (d0 == 0 && (on_faces >= 2 || (above && (!edges || touches_marked_edge(node)))))
          points.push_back(grid.node(i, j, k));
        // The cell edges leaving this node along +x, +y, +z that lie on the surface.
        for (int a = 0; a < 3; ++a) {
          if (node[a] >= hi[a]) continue;
          const int b = (a + 1) % 3, c = (a + 2) % 3;
          if (!on_boundary(b, node[b]) && !on_boundary(c, node[c])) continue;
          if (edges && !edges->marked(node, a)) continue;
          glm::ivec3 next = node;
          ++next[a];
          const double d1 = dist(next.x, next.y, next.z);
          if ((d0 < 0 && d1 > 0) || (d0 > 0 && d1 < 0)) {
            // d0 and d1 have opposite signs: the crossing lies on the edge.
            const glm::dvec3 p = grid.node(i, j, k), q = grid.node(next.x, next.y, next.z);
            points.push_back(p + (q - p) * (d0 / (d0 - d1)));
          }
        }
      }
  if (points.size() < 3) return {};

  // Convex polygon: sort by angle about the centroid in a basis (u, v) with u x v = n (CCW from +n).
  glm::dvec3 centroid(0.0);
  for (const glm::dvec3& p : points) centroid += p;
  centroid /= double(points.size());
  const glm::dvec3 axis = std::abs(n.x) <= std::abs(n.y) && std::abs(n.x) <= std::abs(n.z) ? glm::dvec3(1, 0, 0)
                          : std::abs(n.y) <= std::abs(n.z)                                 ? glm::dvec3(0, 1, 0)
                                                                                           : glm::dvec3(0, 0, 1);
  const glm::dvec3 u = glm::normalize(glm::cross(n, axis));
  const glm::dvec3 v = glm::cross(n, u);
  std::vector<std::pair<double, glm::dvec3>> by_angle;
  by_angle.reserve(points.size());
  for (const glm::dvec3& p : points) {
    const glm::dvec3 r = p - centroid;
    by_angle.emplace_back(std::atan2(glm::dot(r, v), glm::dot(r, u)), p);
  }
  std::sort(by_angle.begin(), by_angle.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<glm::dvec3> polygon;
  polygon.reserve(by_angle.size());
  for (const auto& entry : by_angle) polygon.push_back(entry.second);
  if (polygon_area(polygon, n) <= 1e-14 * scale * scale) return {};

  if (intermediate) {
    // A vertex on the straight line through its neighbours is inside a polygon edge.
    const size_t m = polygon.size();
    for (size_t i = 0; i < m && !*intermediate; ++i) {
      const glm::dvec3 a = polygon[(i + m - 1) % m], b = polygon[i], c = polygon[(i + 1) % m];
      const double turn = glm::dot(glm::cross(b - a, c - b), n);
      *intermediate = turn <= 1e-9 * glm::length(b - a) * glm::length(c - b);
    }
  }
  return polygon;
}

void brick_plane_range(const BrickGrid& grid, const BrickBox& box, const SliceLattice& lattice, int64_t& first,
                       int64_t& last) {
  double lo = 0, hi = 0;
  range_along(brick_box_bounds(grid, box), lattice.normal, lo, hi);
  const double margin = 1e-9 * grid_scale(grid) + 1e-6 * lattice.spacing;
  first = std::max(lattice.first, int64_t(std::floor((lo - margin) / lattice.spacing)));
  last = std::min(lattice.last, int64_t(std::ceil((hi + margin) / lattice.spacing)));
}

}  // namespace lamina
