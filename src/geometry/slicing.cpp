#include "lamina/geometry/slicing.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "lamina/common/error.h"

namespace lamina {

namespace {

// Corner c of the box: bit 0 picks max.x, bit 1 max.y, bit 2 max.z.
glm::dvec3 corner(const Box& box, int c) {
  return {(c & 1) ? box.max.x : box.min.x, (c & 2) ? box.max.y : box.min.y, (c & 4) ? box.max.z : box.min.z};
}

// The 12 edges as pairs of corners that differ in one bit.
constexpr std::array<std::array<int, 2>, 12> kEdges{{{0, 1}, {2, 3}, {4, 5}, {6, 7},
                                                      {0, 2}, {1, 3}, {4, 6}, {5, 7},
                                                      {0, 4}, {1, 5}, {2, 6}, {3, 7}}};

// A length that sizes the tolerances: the box's distance from the origin plus its size.
double box_scale(const Box& box) {
  const glm::dvec3 far = glm::max(glm::abs(box.min), glm::abs(box.max));
  return std::max({far.x, far.y, far.z, glm::length(box.extent()), 1e-300});
}

}  // namespace

void box_range_along(const Box& box, const glm::dvec3& n, double& lo, double& hi) {
  lo = hi = 0;
  for (int a = 0; a < 3; ++a) {
    const double p = n[a] * box.min[a], q = n[a] * box.max[a];
    lo += std::min(p, q);
    hi += std::max(p, q);
  }
}

std::vector<glm::dvec3> slice_polygon(const Box& box, const Plane& plane) {
  const glm::dvec3 n = plane.normal;
  const double scale = box_scale(box);
  // Signed distances; a corner within rounding of the plane is on it, so a
  // plane through a vertex yields that vertex once instead of a near-duplicate.
  const double on_plane = 1e-12 * (scale + std::abs(plane.offset));
  std::array<double, 8> dist{};
  bool below = false, above = false;
  for (int c = 0; c < 8; ++c) {
    double s = glm::dot(n, corner(box, c)) - plane.offset;
    if (!std::isfinite(s)) return {};
    if (std::abs(s) <= on_plane) s = 0;
    dist[size_t(c)] = s;
    below |= s < 0;
    above |= s > 0;
  }
  // The corners on the plane, then the crossings of edges with one end on each
  // side. With no corner on each side only the corners on the plane remain:
  // a point or an edge (dropped below) or a whole face (kept).
  std::vector<glm::dvec3> points;
  points.reserve(12);
  for (int c = 0; c < 8; ++c)
    if (dist[size_t(c)] == 0) points.push_back(corner(box, c));
  if (below && above) {
    for (const auto& e : kEdges) {
      const double da = dist[size_t(e[0])], db = dist[size_t(e[1])];
      if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
        // The crossing at fraction da / (da - db) along the edge; da and db
        // have opposite signs, so the division is safe and the point is on the edge.
        const glm::dvec3 a = corner(box, e[0]), b = corner(box, e[1]);
        points.push_back(a + (b - a) * (da / (da - db)));
      }
    }
  }

  // Merge duplicates (crossings within rounding of a corner on the plane).
  const double same = 1e-10 * scale;
  std::vector<glm::dvec3> unique;
  for (const glm::dvec3& p : points) {
    const bool seen = std::any_of(unique.begin(), unique.end(),
                                  [&](const glm::dvec3& q) { return glm::length(p - q) <= same; });
    if (!seen) unique.push_back(p);
  }
  if (unique.size() < 3) return {};

  // The points are the vertices of a convex polygon; sorting them by angle
  // about their centroid in a basis (u, v) with u x v = n orders them CCW seen from +n.
  glm::dvec3 centroid(0.0);
  for (const glm::dvec3& p : unique) centroid += p;
  centroid /= double(unique.size());
  const glm::dvec3 a = std::abs(n.x) <= std::abs(n.y) && std::abs(n.x) <= std::abs(n.z) ? glm::dvec3(1, 0, 0)
                       : std::abs(n.y) <= std::abs(n.z)                                 ? glm::dvec3(0, 1, 0)
                                                                                        : glm::dvec3(0, 0, 1);
  const glm::dvec3 u = glm::normalize(glm::cross(n, a));
  const glm::dvec3 v = glm::cross(n, u);
  std::vector<std::pair<double, glm::dvec3>> by_angle;
  by_angle.reserve(unique.size());
  for (const glm::dvec3& p : unique) {
    const glm::dvec3 r = p - centroid;
    by_angle.emplace_back(std::atan2(glm::dot(r, v), glm::dot(r, u)), p);
  }
  std::sort(by_angle.begin(), by_angle.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<glm::dvec3> polygon;
  polygon.reserve(by_angle.size());
  for (const auto& [angle, p] : by_angle) polygon.push_back(p);

  // Points along a line (a plane touching an edge, within the tolerances) have no area.
  if (polygon_area(polygon, n) <= 1e-14 * scale * scale) return {};
  return polygon;
}

double polygon_area(const std::vector<glm::dvec3>& polygon, const glm::dvec3& normal) {
  double twice = 0;
  for (size_t i = 1; i + 1 < polygon.size(); ++i)
    twice += glm::dot(glm::cross(polygon[i] - polygon[0], polygon[i + 1] - polygon[0]), normal);
  return 0.5 * twice;
}

SliceLattice make_slice_lattice(const Box& box, const glm::dvec3& normal, double spacing) {
  SliceLattice lattice;
  lattice.normal = normal;
  lattice.spacing = spacing;
  if (!(spacing > 0) || !std::isfinite(spacing)) return lattice;
  double lo = 0, hi = 0;
  box_range_along(box, normal, lo, hi);
  const double margin = 1e-6 * spacing;
  // Smallest k with k d > lo + margin, largest with k d < hi - margin.
  lattice.first = int64_t(std::floor((lo + margin) / spacing)) + 1;
  lattice.last = int64_t(std::ceil((hi - margin) / spacing)) - 1;
  if (lattice.last < lattice.first) lattice.last = lattice.first - 1;
  return lattice;
}

std::vector<int64_t> back_to_front(const SliceLattice& lattice) {
  std::vector<int64_t> order;
  order.reserve(size_t(lattice.count()));
  for (int64_t k = lattice.last; k >= lattice.first; --k) order.push_back(k);
  return order;
}

void append_slice_mesh(const Box& box, const SliceLattice& lattice, int64_t first, int64_t last, SliceMesh& mesh) {
  for (int64_t k = last; k >= first; --k) {
    const std::vector<glm::dvec3> polygon = slice_polygon(box, lattice.plane(k));
    if (polygon.empty()) continue;
    ++mesh.slices;
    mesh.polygon_vertices += int64_t(polygon.size());
    // Plane indices are exact in a float up to 2^24, far beyond kMaxSlicesAcrossDiagonal.
    const float plane = float(k);
    for (size_t i = 1; i + 1 < polygon.size(); ++i)
      for (const glm::dvec3& p : {polygon[0], polygon[i], polygon[i + 1]}) mesh.vertices.emplace_back(glm::vec3(p), plane);
  }
}

double extent_along(const Box& box, const glm::dvec3& direction) {
  const glm::dvec3 e = box.extent();
  return std::abs(direction.x) * e.x + std::abs(direction.y) * e.y + std::abs(direction.z) * e.z;
}

double resolve_sample_distance(const Box& box, const glm::dvec3& voxel_spacing, const glm::dvec3& direction,
                               const SamplingRequest& request) {
  if (request.slices < 0) throw_usage("slices", "must be positive, got " + std::to_string(request.slices));
  if (!(request.sample_distance >= 0) || !std::isfinite(request.sample_distance))
    throw_usage("sample_distance", "must be a positive number, got " + std::to_string(request.sample_distance));
  if (request.slices > 0 && request.sample_distance > 0)
    throw_usage("slices", "cannot be combined with sample_distance");
  double d = 0;
  if (request.sample_distance > 0) {
    d = request.sample_distance;
  } else if (request.slices > 0) {
    d = extent_along(box, direction) / double(request.slices);
  } else {
    d = 0.5 * std::min({voxel_spacing.x, voxel_spacing.y, voxel_spacing.z});
  }
  const double diagonal = glm::length(box.extent());
  if (!(d > 0) || diagonal / d > kMaxSlicesAcrossDiagonal) {
    const std::string flag = request.slices > 0 ? "slices" : "sample_distance";
    throw_usage(flag, "asks for more than " + std::to_string(int64_t(kMaxSlicesAcrossDiagonal)) +
                          " planes across the volume");
  }
  return d;
}

}  // namespace lamina
