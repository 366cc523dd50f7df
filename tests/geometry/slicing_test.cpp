// Slice polygons and the plane lattice (geometry/slicing.h), checked against
// an independent exact cross-section area: the volume of box ∩ {n.p <= t} is
// piecewise polynomial in t (inclusion-exclusion over the box's corners) and
// its derivative dV/dt is the area of the cross-section at t.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "lamina/common/error.h"
#include "lamina/geometry/slicing.h"

namespace lamina {
namespace {

// dV/dt for V(t) = |box ∩ {n.p <= t}|. With m non-zero normal components,
// shifted so the lowest corner is at s = 0 and widths w_i = |n_i| e_i:
//   V(s) = P / (m! prod |n_i|) * sum_{S} (-1)^|S| max(0, s - w_S)^m
// (P the product of the extents along the axes with n_i = 0), so
//   A(s) = P / ((m-1)! prod |n_i|) * sum_{S} (-1)^|S| max(0, s - w_S)^(m-1),
// where for m = 1 the power 0 is the step function.
double exact_area(const Box& box, const glm::dvec3& n, double t) {
  long double inactive = 1, product = 1, s = t;
  std::vector<long double> widths;
  for (int a = 0; a < 3; ++a) {
    const long double e = box.max[a] - box.min[a];
    if (n[a] == 0) {
      inactive *= e;
      continue;
    }
    s -= n[a] * (n[a] > 0 ? box.min[a] : box.max[a]);
    product *= std::abs(n[a]);
    widths.push_back(std::abs(n[a]) * e);
  }
  const int m = int(widths.size());
  long double sum = 0;
  for (int subset = 0; subset < (1 << m); ++subset) {
    long double x = s;
    int bits = 0;
    for (int i = 0; i < m; ++i)
      if (subset & (1 << i)) {
        x -= widths[size_t(i)];
        ++bits;
      }
    const long double term = m == 1 ? (x > 0 ? 1.0L : 0.0L) : std::pow(std::max(x, 0.0L), m - 1);
    sum += (bits % 2 ? -1 : 1) * term;
  }
  const long double factorial = m == 3 ? 2 : 1;
  return double(inactive * sum / (factorial * product));
}

double box_scale(const Box& box) {
  const glm::dvec3 far = glm::max(glm::abs(box.min), glm::abs(box.max));
  return std::max({far.x, far.y, far.z, glm::length(box.extent())});
}

// Every property a slice polygon must have; returns a description of the first violated one.
std::string polygon_problem(const std::vector<glm::dvec3>& poly, const Box& box, const Plane& plane) {
  const double scale = box_scale(box);
  if (poly.size() < 3 || poly.size() > 6) return "vertex count " + std::to_string(poly.size());
  for (const glm::dvec3& p : poly) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return "non-finite vertex";
    if (std::abs(glm::dot(plane.normal, p) - plane.offset) > 1e-9 * scale) return "vertex off the plane";
    if (!box.contains(p, 1e-9 * scale)) return "vertex outside the box";
  }
  for (size_t i = 0; i < poly.size(); ++i)
    for (size_t j = i + 1; j < poly.size(); ++j)
      if (glm::length(poly[i] - poly[j]) <= 1e-12 * scale) return "duplicate vertex";
  // Convex and counter-clockwise about n: every turn is to the left, and the
  // turns add up to one full revolution (no bow-tie, no double winding).
  double turning = 0;
  const size_t m = poly.size();
  for (size_t i = 0; i < m; ++i) {
    const glm::dvec3 a = poly[(i + 1) % m] - poly[i], b = poly[(i + 2) % m] - poly[(i + 1) % m];
    const double cross = glm::dot(glm::cross(a, b), plane.normal);
    if (cross < -1e-9 * scale * scale) return "right turn (not convex or not CCW)";
    turning += std::atan2(cross, glm::dot(a, b));
  }
  if (std::abs(turning - 2 * std::numbers::pi) > 1e-6) return "turning " + std::to_string(turning);
  return "";
}

glm::dvec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  glm::dvec3 v(0.0);
  while (glm::length(v) < 1e-3) v = {g(rng), g(rng), g(rng)};
  return glm::normalize(v);
}

Box random_box(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> corner(-20, 20), size(0.05, 30);
  Box box;
  box.min = {corner(rng), corner(rng), corner(rng)};
  box.max = box.min + glm::dvec3(size(rng), size(rng), size(rng));
  return box;
}

void range_along(const Box& box, const glm::dvec3& n, double& lo, double& hi) {
  lo = hi = 0;
  for (int a = 0; a < 3; ++a) {
    lo += std::min(n[a] * box.min[a], n[a] * box.max[a]);
    hi += std::max(n[a] * box.min[a], n[a] * box.max[a]);
  }
}

TEST(SlicePolygon, RandomPlanesGiveValidPolygonsWithTheExactArea) {
  std::mt19937_64 rng(20240611);
  int non_empty = 0, empty = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Box box = random_box(rng);
    const glm::dvec3 n = random_unit(rng);
    double lo = 0, hi = 0;
    range_along(box, n, lo, hi);
    std::uniform_real_distribution<double> offset(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo));
    const Plane plane{n, offset(rng)};
    const std::vector<glm::dvec3> poly = slice_polygon(box, plane);
    const double exact = exact_area(box, n, plane.offset);
    if (plane.offset <= lo || plane.offset >= hi) {
      EXPECT_TRUE(poly.empty()) << "trial " << trial << ": a plane outside the box gave a polygon";
      ++empty;
      continue;
    }
    const double scale = box_scale(box);
    if (poly.empty()) {
      // Only a sliver within rounding of a corner may vanish.
      EXPECT_LT(exact, 1e-9 * scale * scale) << "trial " << trial;
      continue;
    }
    ++non_empty;
    const std::string problem = polygon_problem(poly, box, plane);
    ASSERT_EQ(problem, "") << "trial " << trial;
    EXPECT_NEAR(polygon_area(poly, n), exact, 1e-9 * std::max(exact, scale * scale * 1e-3)) << "trial " << trial;
  }
  EXPECT_GT(non_empty, 15000);
  EXPECT_GT(empty, 1000);
}

TEST(SlicePolygon, PlanesThroughCornersAndAlongEdgesAreValidOrEmpty) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> pick(0, 7), axis(0, 2);
  std::uniform_real_distribution<double> nudge(-1e-13, 1e-13);
  int checked = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const Box box = random_box(rng);
    const int c = pick(rng);
    const glm::dvec3 v{(c & 1) ? box.max.x : box.min.x, (c & 2) ? box.max.y : box.min.y,
                       (c & 4) ? box.max.z : box.min.z};
    glm::dvec3 n = random_unit(rng);
    if (trial % 2) {
      // Perpendicular to one axis: the plane contains the box edge along it through v.
      n[axis(rng)] = 0;
      if (glm::length(n) < 1e-3) continue;
      n = glm::normalize(n);
    }
    const double scale = box_scale(box);
    for (double shift : {0.0, nudge(rng) * scale}) {
      const Plane plane{n, glm::dot(n, v) + shift};
      const std::vector<glm::dvec3> poly = slice_polygon(box, plane);
      if (poly.empty()) {
        EXPECT_LT(exact_area(box, n, plane.offset), 1e-6 * scale * scale) << "trial " << trial;
        continue;
      }
      ASSERT_EQ(polygon_problem(poly, box, plane), "") << "trial " << trial;
      const double exact = exact_area(box, n, plane.offset);
      EXPECT_NEAR(polygon_area(poly, n), exact, 1e-8 * scale * scale) << "trial " << trial;
      ++checked;
    }
  }
  EXPECT_GT(checked, 4000);
}

TEST(SlicePolygon, UnitCubeDegenerateCases) {
  const Box cube{glm::dvec3(0.0), glm::dvec3(1.0)};
  const glm::dvec3 diagonal = glm::normalize(glm::dvec3(1, 1, 1));
  // Touching at a corner or along an edge: nothing.
  EXPECT_TRUE(slice_polygon(cube, {diagonal, 0.0}).empty());
  EXPECT_TRUE(slice_polygon(cube, {diagonal, std::sqrt(3.0)}).empty());
  const glm::dvec3 edge_normal = glm::normalize(glm::dvec3(1, 1, 0));
  EXPECT_TRUE(slice_polygon(cube, {edge_normal, 0.0}).empty());
  EXPECT_TRUE(slice_polygon(cube, {edge_normal, std::sqrt(2.0)}).empty());
  // Through three corners: the triangle (1,0,0), (0,1,0), (0,0,1).
  const auto triangle = slice_polygon(cube, {diagonal, 1 / std::sqrt(3.0)});
  ASSERT_EQ(triangle.size(), 3u);
  EXPECT_NEAR(polygon_area(triangle, diagonal), std::sqrt(3.0) / 2, 1e-12);
  // The box-diagonal view through the centre: the regular hexagon of side sqrt(2)/2.
  const auto hexagon = slice_polygon(cube, {diagonal, std::sqrt(3.0) / 2});
  ASSERT_EQ(hexagon.size(), 6u);
  EXPECT_NEAR(polygon_area(hexagon, diagonal), 3 * std::sqrt(3.0) / 4, 1e-12);
  // Containing two opposite edges: the diagonal rectangle 1 x sqrt(2).
  for (const Plane& plane : {Plane{edge_normal, 1 / std::sqrt(2.0)},
                             Plane{glm::normalize(glm::dvec3(1, -1, 0)), 0.0}}) {
    const auto rectangle = slice_polygon(cube, plane);
    ASSERT_EQ(rectangle.size(), 4u);
    EXPECT_EQ(polygon_problem(rectangle, cube, plane), "");
    EXPECT_NEAR(polygon_area(rectangle, plane.normal), std::sqrt(2.0), 1e-12);
  }
  // Coincident with a face, from either side: the face, wound about the normal.
  for (const Plane& plane : {Plane{{0, 0, 1}, 1.0}, Plane{{0, 0, 1}, 0.0}, Plane{{0, 0, -1}, -1.0},
                             Plane{{-1, 0, 0}, 0.0}}) {
    const auto face = slice_polygon(cube, plane);
    ASSERT_EQ(face.size(), 4u);
    EXPECT_EQ(polygon_problem(face, cube, plane), "");
    EXPECT_NEAR(polygon_area(face, plane.normal), 1.0, 1e-12);
  }
  // An axis view: a square whatever the offset inside.
  for (double t : {1e-9, 0.25, 0.5, 1 - 1e-9}) {
    const auto square = slice_polygon(cube, {{0, 1, 0}, t});
    ASSERT_EQ(square.size(), 4u);
    EXPECT_NEAR(polygon_area(square, {0, 1, 0}), 1.0, 1e-12);
  }
  // Just outside: nothing.
  EXPECT_TRUE(slice_polygon(cube, {{0, 1, 0}, 1 + 1e-9}).empty());
  EXPECT_TRUE(slice_polygon(cube, {{0, 1, 0}, -1e-9}).empty());
}

TEST(SlicePolygon, AnisotropicBoxDiagonalView) {
  const Box box{glm::dvec3(0.0), glm::dvec3(64 * 0.9, 64 * 0.9, 93 * 1.5)};
  const glm::dvec3 n = glm::normalize(box.extent());
  double lo = 0, hi = 0;
  range_along(box, n, lo, hi);
  for (int i = 1; i < 100; ++i) {
    const Plane plane{n, lo + (hi - lo) * i / 100.0};
    const auto poly = slice_polygon(box, plane);
    ASSERT_EQ(polygon_problem(poly, box, plane), "") << i;
    EXPECT_NEAR(polygon_area(poly, n), exact_area(box, n, plane.offset), 1e-9 * exact_area(box, n, plane.offset));
  }
}

TEST(SliceLattice, PlanesAreWorldAnchoredAndCutTheBox) {
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 500; ++trial) {
    const Box box = random_box(rng);
    const glm::dvec3 n = random_unit(rng);
    const double d = extent_along(box, n) / std::uniform_int_distribution<int>(1, 200)(rng);
    const SliceLattice lattice = make_slice_lattice(box, n, d);
    ASSERT_GE(lattice.count(), 0);
    for (int64_t k = lattice.first; k <= lattice.last; ++k) {
      EXPECT_DOUBLE_EQ(lattice.offset(k), double(k) * d);
      EXPECT_FALSE(slice_polygon(box, lattice.plane(k)).empty()) << "trial " << trial << " k " << k;
    }
    double lo = 0, hi = 0;
    range_along(box, n, lo, hi);
    EXPECT_LE(lattice.offset(lattice.first - 1), lo + 1e-6 * d);
    EXPECT_GE(lattice.offset(lattice.last + 1), hi - 1e-6 * d);
    // A brick of the box is cut by a subset of the same planes.
    Box brick = box;
    brick.max = box.min + 0.5 * box.extent();
    const SliceLattice sub = make_slice_lattice(brick, n, d);
    EXPECT_GE(sub.first, lattice.first);
    EXPECT_LE(sub.last, lattice.last);
  }
}

TEST(SliceLattice, AxisViewOfAVoxelGridSkipsTheFaces) {
  // 10 voxels of 1 along z, 2 slices per voxel: planes at 0.5, 1, ..., 9.5 (the faces at 0 and 10 are not drawn).
  const Box box{glm::dvec3(0.0), glm::dvec3(4, 5, 10)};
  const SliceLattice lattice = make_slice_lattice(box, {0, 0, -1}, 0.5);
  EXPECT_EQ(lattice.first, -19);
  EXPECT_EQ(lattice.last, -1);
  const std::vector<int64_t> order = back_to_front(lattice);
  ASSERT_EQ(order.size(), 19u);
  EXPECT_EQ(order.front(), -1);   // farthest along -z: the plane z = 0.5
  EXPECT_EQ(order.back(), -19);
}

TEST(SampleDistance, RulesOfSlicesAndSampleDistance) {
  const Box box{glm::dvec3(0.0), glm::dvec3(64 * 0.9, 64 * 0.9, 93 * 1.5)};
  const glm::dvec3 spacing(0.9, 0.9, 1.5);
  const glm::dvec3 n = glm::normalize(glm::dvec3(1, -2, 3));
  EXPECT_DOUBLE_EQ(resolve_sample_distance(box, spacing, n, {}), 0.45);
  EXPECT_DOUBLE_EQ(resolve_sample_distance(box, spacing, n, {0, 0.3}), 0.3);
  const double extent = (1 * 57.6 + 2 * 57.6 + 3 * 139.5) / std::sqrt(14.0);
  EXPECT_NEAR(extent_along(box, n), extent, 1e-12);
  EXPECT_NEAR(resolve_sample_distance(box, spacing, n, {100, 0}), extent / 100, 1e-12);
  // N slices across the extent: N planes, or N - 1 when the lattice meets both ends.
  for (int64_t slices : {1, 7, 100, 333}) {
    const double d = resolve_sample_distance(box, spacing, n, {slices, 0});
    const SliceLattice lattice = make_slice_lattice(box, n, d);
    EXPECT_GE(lattice.count(), slices - 1);
    EXPECT_LE(lattice.count(), slices);
  }
  auto kind = [&](const SamplingRequest& r) {
    try {
      resolve_sample_distance(box, spacing, n, r);
    } catch (const Error& e) {
      return int(e.kind);
    }
    return 0;
  };
  EXPECT_EQ(kind({10, 0.5}), int(ErrorKind::usage));
  EXPECT_EQ(kind({-1, 0}), int(ErrorKind::usage));
  EXPECT_EQ(kind({0, -0.5}), int(ErrorKind::usage));
  EXPECT_EQ(kind({0, std::nan("")}), int(ErrorKind::usage));
  EXPECT_EQ(kind({0, 1e-9}), int(ErrorKind::usage));
  EXPECT_EQ(kind({int64_t(1) << 40, 0}), int(ErrorKind::usage));
}

TEST(SliceMesh, FansCoverEachPolygonBackToFront) {
  const Box box{glm::dvec3(0.0), glm::dvec3(3, 4, 5)};
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, -0.5, 0.8));
  const SliceLattice lattice = make_slice_lattice(box, n, 0.25);
  SliceMesh mesh;
  append_slice_mesh(box, lattice, lattice.first, lattice.last, mesh);
  EXPECT_EQ(mesh.slices, lattice.count());
  EXPECT_EQ(mesh.triangles(), mesh.polygon_vertices - 2 * mesh.slices);
  double area = 0, expected = 0;
  float previous = INFINITY;
  for (size_t i = 0; i < mesh.vertices.size(); i += 3) {
    const glm::dvec3 a(mesh.vertices[i]), b(mesh.vertices[i + 1]), c(mesh.vertices[i + 2]);
    const double twice = glm::dot(glm::cross(b - a, c - a), n);
    EXPECT_GT(twice, 0) << "triangle " << i / 3 << " is not CCW about n";
    area += 0.5 * twice;
    const float k = mesh.vertices[i].w;
    EXPECT_EQ(k, mesh.vertices[i + 1].w);
    EXPECT_LE(k, previous) << "planes out of back-to-front order";
    previous = k;
    EXPECT_NEAR(glm::dot(n, a), lattice.offset(int64_t(k)), 1e-5);
  }
  for (int64_t k = lattice.first; k <= lattice.last; ++k) expected += exact_area(box, n, lattice.offset(k));
  EXPECT_NEAR(area, expected, 1e-4 * expected);
}

}  // namespace
}  // namespace lamina
