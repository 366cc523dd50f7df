// Bricks for empty-space skipping (geometry/bricks.h): the value ranges cover
// every trilinear sample, merged boxes partition the occupied bricks, and
// box polygons on one plane tile it with no gap, overlap or T-junction.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "geometry/bricks.h"

namespace lamina {
namespace {

// Cell-centred trilinear interpolation with clamped indices (SPEC 1), in voxel units.
float trilinear(const std::vector<float>& v, const glm::ivec3& d, const glm::dvec3& voxel) {
  const glm::dvec3 u = voxel - 0.5;
  const glm::ivec3 base(glm::floor(u));
  const glm::dvec3 f = u - glm::dvec3(base);
  double sum = 0;
  for (int c = 0; c < 8; ++c) {
    const glm::ivec3 q = glm::clamp(base + glm::ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1), glm::ivec3(0), d - 1);
    const double w = ((c & 1) ? f.x : 1 - f.x) * ((c & 2) ? f.y : 1 - f.y) * ((c & 4) ? f.z : 1 - f.z);
    sum += w * v[size_t(q.x + d.x * (q.y + d.y * q.z))];
  }
  return float(sum);
}

TEST(Bricks, GridCoversTheVolumeWithPartialLastBricks) {
  const BrickGrid grid = make_brick_grid({37, 16, 9}, {0.5, 1.0, 2.0}, 8);
  EXPECT_EQ(grid.bricks, glm::ivec3(5, 2, 2));
  EXPECT_EQ(grid.count(), 20);
  EXPECT_DOUBLE_EQ(grid.line(0, 4), 16.0);
  EXPECT_DOUBLE_EQ(grid.line(0, 5), 18.5) << "the last brick ends at the volume's face";
  EXPECT_DOUBLE_EQ(grid.line(2, 2), 18.0);
}

TEST(Bricks, RangesHoldEveryTrilinearSampleInTheBrick) {
  const glm::ivec3 d(37, 20, 11);
  const BrickGrid grid = make_brick_grid(d, {1.0, 0.7, 1.3}, 8);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> value(-50.0f, 50.0f);
  std::vector<float> v(size_t(d.x * d.y * d.z));
  for (float& x : v) x = value(rng);
  const std::vector<BrickRange> ranges = brick_ranges(grid, v);
  ASSERT_EQ(ranges.size(), size_t(grid.count()));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < grid.bricks.z; ++k)
    for (int j = 0; j < grid.bricks.y; ++j)
      for (int i = 0; i < grid.bricks.x; ++i) {
        const BrickRange r = ranges[size_t(grid.index(i, j, k))];
        const Box box = brick_box_bounds(grid, {{i, j, k}, {i + 1, j + 1, k + 1}});
        float seen_lo = INFINITY, seen_hi = -INFINITY;
        for (int s = 0; s < 400; ++s) {
          // Points inside and on the box's faces (corners included every few samples).
          glm::dvec3 t(unit(rng), unit(rng), unit(rng));
          if (s % 8 == 0) t = glm::round(t);
          const glm::dvec3 p = box.min + t * (box.max - box.min);
          const float x = trilinear(v, d, p / grid.spacing);
          EXPECT_GE(x, r.lo - 1e-4f);
          EXPECT_LE(x, r.hi + 1e-4f);
          seen_lo = std::min(seen_lo, x);
          seen_hi = std::max(seen_hi, x);
        }
        // Tight: the range is that of the brick's voxels and a one-voxel border, no wider.
        EXPECT_LE(r.hi - r.lo, 100.0f);
        EXPECT_LE(r.lo, seen_lo);
        EXPECT_GE(r.hi, seen_hi);
      }
  // A brick's range is exactly its voxels plus the border.
  const BrickRange r = ranges[size_t(grid.index(1, 1, 0))];
  float lo = INFINITY, hi = -INFINITY;
  for (int z = 0; z <= 8; ++z)
    for (int y = 7; y <= 16 && y < d.y; ++y)
      for (int x = 7; x <= 16; ++x) {
        lo = std::min(lo, v[size_t(x + d.x * (y + d.y * z))]);
        hi = std::max(hi, v[size_t(x + d.x * (y + d.y * z))]);
      }
  EXPECT_EQ(r.lo, lo);
  EXPECT_EQ(r.hi, hi);

  for (const auto& [reach_lo, reach_hi] : {std::pair{glm::ivec3(-1), glm::ivec3(1)}, std::pair{glm::ivec3(0, -1, 0), glm::ivec3(1, 0, 0)}}) {
    const std::vector<BrickRange> wide = dilate_brick_ranges(grid, ranges, reach_lo, reach_hi);
    for (int k = 0; k < grid.bricks.z; ++k)
      for (int j = 0; j < grid.bricks.y; ++j)
        for (int i = 0; i < grid.bricks.x; ++i) {
          BrickRange expected{INFINITY, -INFINITY};
          for (int n = 0; n < 27; ++n) {
            const glm::ivec3 offset = glm::ivec3(n % 3, (n / 3) % 3, n / 9) - 1;
            const glm::ivec3 q = glm::ivec3(i, j, k) + offset;
            if (glm::any(glm::lessThan(offset, reach_lo)) || glm::any(glm::greaterThan(offset, reach_hi))) continue;
            if (glm::any(glm::lessThan(q, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(q, grid.bricks))) continue;
            expected.lo = std::min(expected.lo, ranges[size_t(grid.index(q.x, q.y, q.z))].lo);
            expected.hi = std::max(expected.hi, ranges[size_t(grid.index(q.x, q.y, q.z))].hi);
          }
          EXPECT_EQ(wide[size_t(grid.index(i, j, k))].lo, expected.lo);
          EXPECT_EQ(wide[size_t(grid.index(i, j, k))].hi, expected.hi);
        }
  }
}

TEST(Bricks, MergedBoxesPartitionTheOccupiedBricks) {
  const BrickGrid grid = make_brick_grid({90, 70, 50}, {1.0, 1.0, 1.0}, 10);
  std::mt19937 rng(11);
  for (double fill : {0.0, 0.2, 0.7, 1.0}) {
    std::bernoulli_distribution coin(fill);
    std::vector<uint8_t> occupied(size_t(grid.count()));
    for (uint8_t& o : occupied) o = coin(rng) ? 1 : 0;
    const std::vector<BrickBox> boxes = merge_bricks(grid, occupied);
    std::vector<int> covered(occupied.size(), 0);
    for (const BrickBox& b : boxes) {
      ASSERT_TRUE(glm::all(glm::lessThan(b.lo, b.hi)));
      for (int z = b.lo.z; z < b.hi.z; ++z)
        for (int y = b.lo.y; y < b.hi.y; ++y)
          for (int x = b.lo.x; x < b.hi.x; ++x) ++covered[size_t(grid.index(x, y, z))];
    }
    for (size_t i = 0; i < occupied.size(); ++i) ASSERT_EQ(covered[i], occupied[i]) << "brick " << i << " at fill " << fill;
    if (fill == 1.0) {
      EXPECT_EQ(boxes.size(), 1u);
    } else if (fill == 0.0) {
      EXPECT_TRUE(boxes.empty());
    } else if (fill == 0.7) {
      EXPECT_LT(boxes.size(), size_t(0.7 * double(grid.count()) / 2)) << "merging should cut the count";
    }
  }
}

// Every vertex of one polygon that lies on another polygon's boundary is
// bit-identical to one of that polygon's vertices (no T-junction).
void expect_conforming(const std::vector<std::vector<glm::dvec3>>& polygons, double tolerance) {
  for (size_t a = 0; a < polygons.size(); ++a)
    for (size_t b = 0; b < polygons.size(); ++b) {
      if (a == b) continue;
      const auto& q = polygons[b];
      for (const glm::dvec3& p : polygons[a])
        for (size_t e = 0; e < q.size(); ++e) {
          const glm::dvec3 s = q[e], t = q[(e + 1) % q.size()];
          const double along = glm::dot(p - s, t - s) / glm::dot(t - s, t - s);
          if (along < -1e-12 || along > 1 + 1e-12) continue;
          if (glm::length(p - (s + along * (t - s))) > tolerance) continue;
          const bool is_vertex = std::any_of(q.begin(), q.end(), [&](const glm::dvec3& r) { return r == p; });
          ASSERT_TRUE(is_vertex) << "T-junction: a vertex of polygon " << a << " lies inside an edge of polygon " << b;
        }
    }
}

TEST(Bricks, BoxPolygonsTileEachPlaneExactly) {
  const BrickGrid grid = make_brick_grid({45, 40, 33}, {1.0, 0.8, 1.25}, 8);
  const Box whole = brick_box_bounds(grid, {{0, 0, 0}, grid.bricks});
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss;
  std::bernoulli_distribution coin(0.45);
  for (int trial = 0; trial < 40; ++trial) {
    glm::dvec3 n = glm::normalize(glm::dvec3(gauss(rng), gauss(rng), gauss(rng)));
    if (trial == 0) n = {0.0, 0.0, 1.0};
    if (trial == 1) n = glm::normalize(glm::dvec3(1.0, 1.0, 0.0));
    std::vector<uint8_t> occupied(size_t(grid.count()));
    for (uint8_t& o : occupied) o = coin(rng) ? 1 : 0;
    const std::vector<BrickBox> boxes = merge_bricks(grid, occupied);
    const BoxEdgeMarks edges = mark_box_edges(grid, boxes);
    size_t dense_vertices = 0, sparse_vertices = 0;
    const SliceLattice lattice = make_slice_lattice(whole, n, 0.5);
    // Every plane of the axis view (some lie on the bricks' faces), every 7th of the others.
    for (int64_t k = lattice.first; k <= lattice.last; k += trial == 0 ? 1 : 7) {
      const Plane plane = lattice.plane(k);
      // The occupied bricks' own cross-sections: the area the boxes must cover.
      double brick_area = 0;
      for (int z = 0; z < grid.bricks.z; ++z)
        for (int y = 0; y < grid.bricks.y; ++y)
          for (int x = 0; x < grid.bricks.x; ++x)
            if (occupied[size_t(grid.index(x, y, z))]) {
              const Box box = brick_box_bounds(grid, {{x, y, z}, {x + 1, y + 1, z + 1}});
              // A plane on the brick's near face is the far face of the brick before it.
              const double nearest = glm::dot(n, glm::mix(box.max, box.min, glm::dvec3(glm::greaterThan(n, glm::dvec3(0.0)))));
              if (std::abs(nearest - plane.offset) > 1e-9) brick_area += polygon_area(slice_polygon(box, plane), n);
            }
      std::vector<std::vector<glm::dvec3>> polygons;
      double area = 0;
      for (const BrickBox& b : boxes) {
        std::vector<glm::dvec3> p = brick_slice_polygon(grid, b, plane);
        if (p.empty()) continue;
        const double a = polygon_area(p, n);
        EXPECT_GT(a, 0) << "counter-clockwise seen from +normal";
        for (const glm::dvec3& v : p) {
          EXPECT_NEAR(glm::dot(v, n), plane.offset, 1e-9);
          EXPECT_TRUE(brick_box_bounds(grid, b).contains(v, 1e-9));
        }
        area += a;
        polygons.push_back(std::move(p));
      }
      EXPECT_NEAR(area, brick_area, 1e-9 * (1 + brick_area)) << "trial " << trial << " plane " << k;
      expect_conforming(polygons, 1e-9);
      // With vertices only on the boxes' edges: the same area, still no T-junction.
      std::vector<std::vector<glm::dvec3>> sparse;
      double sparse_area = 0;
      for (const BrickBox& b : boxes) {
        std::vector<glm::dvec3> p = brick_slice_polygon(grid, b, plane, &edges, nullptr);
        if (p.empty()) continue;
        sparse_area += polygon_area(p, n);
        sparse.push_back(std::move(p));
      }
      for (const auto& p : polygons) dense_vertices += p.size();
      for (const auto& p : sparse) sparse_vertices += p.size();
      EXPECT_EQ(sparse.size(), polygons.size());
      EXPECT_NEAR(sparse_area, brick_area, 1e-9 * (1 + brick_area)) << "trial " << trial << " plane " << k;
      expect_conforming(sparse, 1e-9);
      // The whole grid as one box gives the box's cross-section.
      const double full = polygon_area(brick_slice_polygon(grid, {{0, 0, 0}, grid.bricks}, plane), n);
      EXPECT_NEAR(full, polygon_area(slice_polygon(whole, plane), n), 1e-9 * (1 + full));
    }
    EXPECT_LT(sparse_vertices, dense_vertices) << "trial " << trial;
  }
}

TEST(Bricks, APlaneOnASharedFaceIsDrawnOnce) {
  const BrickGrid grid = make_brick_grid({16, 8, 8}, {1.0, 1.0, 1.0}, 8);
  const BrickBox a{{0, 0, 0}, {1, 1, 1}}, b{{1, 0, 0}, {2, 1, 1}};
  for (double sign : {1.0, -1.0}) {
    const Plane plane{{sign, 0.0, 0.0}, sign * 8.0};
    const auto pa = brick_slice_polygon(grid, a, plane), pb = brick_slice_polygon(grid, b, plane);
    // Along +x the face belongs to the box before it (a), along -x to b.
    EXPECT_EQ(pa.empty(), sign < 0);
    EXPECT_EQ(pb.empty(), sign > 0);
    const auto& face = sign > 0 ? pa : pb;
    EXPECT_NEAR(polygon_area(face, plane.normal), 64.0, 1e-12);
    // The whole box cut there gives the same square.
    const auto whole = brick_slice_polygon(grid, {{0, 0, 0}, {2, 1, 1}}, plane);
    EXPECT_NEAR(polygon_area(whole, plane.normal), 64.0, 1e-12);
  }
  // Touching an edge or a corner only: nothing.
  EXPECT_TRUE(brick_slice_polygon(grid, a, Plane{glm::normalize(glm::dvec3(1, 1, 0)), 0.0}).empty());
  EXPECT_TRUE(brick_slice_polygon(grid, a, Plane{glm::normalize(glm::dvec3(1, 1, 1)), std::sqrt(3.0) * 8}).empty());
}

TEST(Bricks, IntermediateVerticesAreReported) {
  const BrickGrid grid = make_brick_grid({32, 8, 8}, {1.0, 1.0, 1.0}, 8);
  bool intermediate = true;
  const Plane plane{glm::normalize(glm::dvec3(0.02, 0.05, 1.0)), 4.0};
  const auto single = brick_slice_polygon(grid, {{0, 0, 0}, {1, 1, 1}}, plane, &intermediate);
  EXPECT_EQ(single.size(), 4u);
  EXPECT_FALSE(intermediate);
  const auto run = brick_slice_polygon(grid, {{0, 0, 0}, {4, 1, 1}}, plane, &intermediate);
  EXPECT_EQ(run.size(), 4u + 2u * 3u) << "the grid lines x = 8, 16, 24 cross both long edges";
  EXPECT_TRUE(intermediate);
}

TEST(Bricks, PlaneRangeHoldsEveryCuttingPlane) {
  const BrickGrid grid = make_brick_grid({40, 40, 40}, {1.0, 1.0, 1.0}, 8);
  const Box whole = brick_box_bounds(grid, {{0, 0, 0}, grid.bricks});
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, -0.5, 0.8));
  const SliceLattice lattice = make_slice_lattice(whole, n, 0.37);
  const BrickBox box{{1, 2, 0}, {3, 3, 2}};
  int64_t first = 0, last = 0;
  brick_plane_range(grid, box, lattice, first, last);
  for (int64_t k = lattice.first; k <= lattice.last; ++k) {
    const bool cuts = !brick_slice_polygon(grid, box, lattice.plane(k)).empty();
    if (cuts) {
      EXPECT_TRUE(k >= first && k <= last) << k;
    }
  }
  EXPECT_LT(last - first, lattice.count() / 2);
}

}  // namespace
}  // namespace lamina
