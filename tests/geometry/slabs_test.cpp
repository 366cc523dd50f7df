// Slabs for slice3d (geometry/slabs.h), checked against their contracts by
// sampling: a slab's polygon holds the projection of every sample of the box
// on its planes with the margin to spare and nothing beyond the grown box's
// projection; rows partition the occupied bricks; and no ray meets two rows
// against their sorted order.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "geometry/slabs.h"

namespace lamina {
namespace {

// A unit normal: axis-aligned, with one zero component, or random.
glm::dvec3 test_normal(int trial, std::mt19937& rng) {
  std::normal_distribution<double> gauss;
  glm::dvec3 n(gauss(rng), gauss(rng), gauss(rng));
  if (trial % 5 == 0) n = glm::dvec3(0.0);
  if (trial % 5 <= 1) n[trial / 5 % 3] = 0;
  if (trial % 5 == 0) n[(trial / 5 + 1) % 3] = trial % 2 ? 1.0 : -1.0;
  return glm::normalize(n);
}

// The least signed distance from q (on the polygon's plane) to the lines of
// the polygon's edges, positive inside a polygon counter-clockwise about n:
// for a convex polygon, q's distance to its boundary when q is inside.
double inside_distance(const std::vector<glm::dvec3>& polygon, const glm::dvec3& n, const glm::dvec3& q) {
  double d = INFINITY;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const glm::dvec3 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    d = std::min(d, glm::dot(glm::cross(b - a, q - a), n) / glm::length(b - a));
  }
  return d;
}

// Convex and counter-clockwise about n: every turn is to the left and the
// turns add up to one full revolution (no polygon winding twice).
std::string convexity_problem(const std::vector<glm::dvec3>& polygon, const glm::dvec3& n) {
  const size_t m = polygon.size();
  if (m < 3) return "fewer than 3 vertices";
  double turning = 0;
  for (size_t i = 0; i < m; ++i) {
    const glm::dvec3 a = polygon[(i + m - 1) % m], b = polygon[i], c = polygon[(i + 1) % m];
    const glm::dvec3 e0 = b - a, e1 = c - b;
    const double sine = glm::dot(glm::cross(e0, e1), n), cosine = glm::dot(e0, e1);
    if (sine < -1e-12 * glm::length(e0) * glm::length(e1)) return "a right turn at vertex " + std::to_string(i);
    turning += std::atan2(sine, cosine);
  }
  if (std::abs(turning - 2 * std::numbers::pi) > 1e-6) return "total turning " + std::to_string(turning);
  return "";
}

// Checks slab_cover_polygon's contract for one slab; `scale` sizes the rounding tolerance.
// Counts in `samples` the points of the box checked.
void check_slab(const Box& box, const SliceLattice& lattice, int64_t first, int64_t last, const ViewRays& rays,
                double margin, double scale, std::mt19937& rng, const std::string& what, int64_t& samples) {
  SCOPED_TRACE(what);
  const std::vector<glm::dvec3> polygon = slab_cover_polygon(box, lattice, first, last, rays, margin);
  const glm::dvec3 n = lattice.normal;
  const double front = lattice.offset(first), back = lattice.offset(last);
  const double eye_offset = glm::dot(n, rays.eye);
  const double tolerance = 1e-9 * scale;
  const Box grown{box.min - margin, box.max + margin};

  // Non-empty exactly when the slab's planes meet the grown box (away from grazing).
  double lo = 0, hi = 0;
  box_range_along(grown, n, lo, hi);
  const double overlap = std::min(hi, back) - std::max(lo, front);
  const double thin = first == last ? std::min(front - lo, hi - front) : overlap;
  if (thin > tolerance) {
    ASSERT_FALSE(polygon.empty());
  }
  if (overlap < -tolerance || (first == last && thin < -tolerance)) {
    ASSERT_TRUE(polygon.empty());
    return;
  }
  if (polygon.empty()) return;

  const std::string convexity = convexity_problem(polygon, n);
  ASSERT_EQ(convexity, "") << "not convex and counter-clockwise about the normal";
  for (const glm::dvec3& v : polygon) {
    ASSERT_NEAR(glm::dot(n, v), front, 1e-9 * std::max(1.0, std::abs(front))) << "a vertex off plane first";
    // Tight: the vertex is the projection of a point of the grown box between
    // planes first and last (its ray, over that stretch, meets the box).
    Ray ray{v, n};
    double length = back - front;
    if (rays.perspective) {
      ray.direction = glm::normalize(v - rays.eye);
      length = glm::length(v - rays.eye) * ((back - eye_offset) / (front - eye_offset) - 1);
    }
    const Box loose{grown.min - tolerance, grown.max + tolerance};
    const std::optional<RayInterval> hit = intersect_ray_box(ray, loose);
    ASSERT_TRUE(hit && hit->t_enter <= length + tolerance) << "a vertex beyond the grown box's projection";
  }

  // Coverage: the box's points on every plane of the slab (the cross-section's
  // corners, points on its edges and inside it), projected along their rays.
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int64_t k = first; k <= last; ++k) {
    const std::vector<glm::dvec3> section = slice_polygon(box, lattice.plane(k));
    if (section.empty()) continue;
    std::vector<glm::dvec3> points = section;
    for (size_t i = 0; i < section.size(); ++i) {
      const glm::dvec3 a = section[i], b = section[(i + 1) % section.size()], c = section[(i + 2) % section.size()];
      for (int r = 0; r < 3; ++r) {
        points.push_back(glm::mix(a, b, unit(rng)));
        double u = unit(rng), w = unit(rng);
        if (u + w > 1) u = 1 - u, w = 1 - w;
        points.push_back(section[0] + u * (b - section[0]) + w * (c - section[0]));
      }
    }
    for (const glm::dvec3& p : points) {
      const double s = rays.perspective ? (front - eye_offset) / (glm::dot(n, p) - eye_offset) : 1.0;
      const glm::dvec3 q = rays.perspective ? rays.eye + s * (p - rays.eye) : p - (glm::dot(n, p) - front) * n;
      const double inside = inside_distance(polygon, n, q);
      ASSERT_GE(inside, margin * s - tolerance)
          << "plane " << k << ": the ray through (" << p.x << ", " << p.y << ", " << p.z << ") crosses plane first "
          << margin * s - inside << " too close to the edge or outside";
      ++samples;
    }
  }
}

TEST(Slabs, CoverPolygonOfAnAxisViewIsTheGrownBoxsShadow) {
  const Box box{{0.0, 0.0, 0.0}, {2.0, 2.0, 2.0}};
  const SliceLattice lattice{{0.0, 0.0, 1.0}, 0.5, 0, 4};
  // Orthographic: the grown square on plane 1 (z = 0.5).
  const std::vector<glm::dvec3> square = slab_cover_polygon(box, lattice, 1, 3, ViewRays{{0.0, 0.0, 1.0}}, 0.1);
  EXPECT_NEAR(polygon_area(square, lattice.normal), 2.2 * 2.2, 1e-12);
  // From an eye at (5, 1, -1): the hull of the grown square at z = 0.5 and
  // its shadow from z = 1.5 (scaled by 1.5 / 2.5 towards the eye), i.e.
  // x in [1.94, 3.26], y in [0.34, 1.66]: the square plus a trapezoid.
  const ViewRays eye{{0.0, 0.0, 1.0}, true, {5.0, 1.0, -1.0}};
  const std::vector<glm::dvec3> shadow = slab_cover_polygon(box, lattice, 1, 3, eye, 0.1);
  EXPECT_NEAR(polygon_area(shadow, lattice.normal), 2.2 * 2.2 + 1.16 * (2.2 + 1.32) / 2, 1e-12);
  // Planes that miss the grown box, and no planes.
  EXPECT_TRUE(slab_cover_polygon(box, lattice, 5, 8, ViewRays{{0.0, 0.0, 1.0}}, 0.1).empty());
  EXPECT_TRUE(slab_cover_polygon(box, lattice, -4, -1, eye, 0.1).empty());
  EXPECT_TRUE(slab_cover_polygon(box, lattice, 3, 2, eye, 0.1).empty());
  EXPECT_FALSE(slab_cover_polygon(box, lattice, -4, 0, eye, 0.1).empty()) << "plane 0 cuts the grown box";
}

// Random boxes, normals, spacings, margins and slabs seen by `view` (0:
// orthographic, 1: an eye outside the box, 2: an eye inside a larger volume
// the box is part of), always with the eye in front of plane `first`.
void check_random_slabs(int view, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss;
  int64_t samples = 0;
  for (int trial = 0; trial < 800; ++trial) {
    const glm::dvec3 n = test_normal(trial, rng);
    const double spacing = 0.02 * std::pow(75.0, unit(rng));
    const double margin = trial % 4 == 0 ? 0.0 : 0.3 * unit(rng);
    Box box;
    ViewRays rays{n};
    if (view < 2) {
      box.min = glm::dvec3(unit(rng), unit(rng), unit(rng)) * 10.0 - 5.0;
      box.max = box.min + 0.2 + glm::dvec3(unit(rng), unit(rng), unit(rng)) * 6.0;
    } else {
      // A sub-box of the volume [0, 8] x [0, 6] x [0, 5] and an eye anywhere in the volume.
      const glm::dvec3 volume(8.0, 6.0, 5.0);
      const glm::dvec3 a = glm::dvec3(unit(rng), unit(rng), unit(rng)) * volume;
      const glm::dvec3 b = glm::dvec3(unit(rng), unit(rng), unit(rng)) * volume;
      box = {glm::min(a, b), glm::max(a, b) + 0.05};
      rays.perspective = true;
      rays.eye = glm::dvec3(unit(rng), unit(rng), unit(rng)) * volume;
    }
    if (view == 1) {
      rays.perspective = true;
      do {
        rays.eye = box.center() + glm::dvec3(gauss(rng), gauss(rng), gauss(rng)) * 2.0 * box.radius();
      } while (box.contains(rays.eye, margin));
    }
    double lo = 0, hi = 0;
    box_range_along(box, n, lo, hi);
    int64_t k_lo = int64_t(std::floor((lo - 2 * margin) / spacing)) - 2;
    const int64_t k_hi = int64_t(std::ceil((hi + 2 * margin) / spacing)) + 2;
    if (rays.perspective) k_lo = std::max(k_lo, int64_t(std::floor(glm::dot(n, rays.eye) / spacing)) + 1);
    if (k_lo > k_hi) {
      --trial;  // the eye is beyond the box along the normal: draw another
      continue;
    }
    const int64_t first = k_lo + int64_t(unit(rng) * double(k_hi - k_lo + 1));
    const int64_t last = first + int64_t(unit(rng) * 41.0);
    const SliceLattice lattice{n, spacing, k_lo, k_hi};
    std::ostringstream what;
    what << "view " << view << " trial " << trial << " planes " << first << ".." << last;
    check_slab(box, lattice, first, last, rays, margin, 20.0, rng, what.str(), samples);
    if (testing::Test::HasFatalFailure()) return;
  }
  EXPECT_GT(samples, 50000) << "too few samples to trust";
}

TEST(Slabs, CoverPolygonHoldsEveryOrthographicSample) { check_random_slabs(0, 7); }
TEST(Slabs, CoverPolygonHoldsEverySampleSeenFromOutside) { check_random_slabs(1, 8); }
TEST(Slabs, CoverPolygonHoldsEverySampleSeenFromInsideTheVolume) { check_random_slabs(2, 9); }

// A grid of 1..12 bricks along x (long rows, some several bricks each side
// of an eye in them) and 1..7 along y and z, whose last bricks are partial.
BrickGrid random_grid(std::mt19937& rng) {
  std::uniform_int_distribution<int> pick(0, 2);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int size = 4 << pick(rng);
  glm::ivec3 dims;
  for (int a = 0; a < 3; ++a) {
    const int bricks = 1 + int(unit(rng) * (a == 0 ? 12 : 7));
    dims[a] = (bricks - 1) * size + 1 + int(unit(rng) * size);
  }
  return make_brick_grid(dims, 0.3 + 1.7 * glm::dvec3(unit(rng), unit(rng), unit(rng)), size);
}

std::vector<uint8_t> random_occupancy(const BrickGrid& grid, double fill, std::mt19937& rng) {
  std::bernoulli_distribution coin(fill);
  std::vector<uint8_t> occupied(size_t(grid.count()));
  for (uint8_t& o : occupied) o = coin(rng) ? 1 : 0;
  return occupied;
}

TEST(Slabs, RowsPartitionTheOccupiedBricksIntoMaximalRuns) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 60; ++trial) {
    const BrickGrid grid = random_grid(rng);
    const double fill = std::array{0.0, 0.15, 0.4, 0.7, 0.95, 1.0}[size_t(trial % 6)];
    const std::vector<uint8_t> occupied = random_occupancy(grid, fill, rng);
    const int axis = trial % 3, b = (axis + 1) % 3, c = (axis + 2) % 3;
    SCOPED_TRACE("rows along axis " + std::to_string(axis));
    const std::vector<BrickBox> rows = merge_brick_rows(grid, occupied, axis);
    std::vector<int> covered(occupied.size(), 0);
    auto is_occupied = [&](const glm::ivec3& q) { return occupied[size_t(grid.index(q.x, q.y, q.z))] != 0; };
    for (const BrickBox& r : rows) {
      ASSERT_TRUE(glm::all(glm::greaterThanEqual(r.lo, glm::ivec3(0))));
      ASSERT_TRUE(glm::all(glm::lessThanEqual(r.hi, grid.bricks)));
      ASSERT_LT(r.lo[axis], r.hi[axis]);
      ASSERT_EQ(r.hi[b], r.lo[b] + 1) << "one brick across";
      ASSERT_EQ(r.hi[c], r.lo[c] + 1) << "one brick across";
      for (glm::ivec3 q = r.lo; q[axis] < r.hi[axis]; ++q[axis]) {
        ASSERT_TRUE(is_occupied(q)) << "an empty brick in a row";
        ++covered[size_t(grid.index(q.x, q.y, q.z))];
      }
      // Maximal: the bricks just before and after the run are empty.
      glm::ivec3 before = r.lo, after = r.lo;
      --before[axis];
      after[axis] = r.hi[axis];
      if (r.lo[axis] > 0) {
        ASSERT_FALSE(is_occupied(before)) << "a row that could extend down its axis";
      }
      if (r.hi[axis] < grid.bricks[axis]) {
        ASSERT_FALSE(is_occupied(after)) << "a row that could extend up its axis";
      }
    }
    for (size_t i = 0; i < occupied.size(); ++i)
      ASSERT_EQ(covered[i], int(occupied[i])) << "brick " << i << " in " << covered[i] << " rows, fill " << fill;
    if (fill == 1.0) {
      EXPECT_EQ(rows.size(), size_t(grid.bricks[b]) * size_t(grid.bricks[c]));
    }
    if (fill == 0.0) {
      EXPECT_TRUE(rows.empty());
    }
  }
}

// Shoots `count` rays of `rays` through the grid and checks that each meets
// the interiors of the rows in their list order: returns the first ray that
// does not (empty when none) and counts in `pairs` the consecutive pairs of
// rows met (how much was checked).
std::string ray_order_problem(const BrickGrid& grid, const std::vector<BrickBox>& rows, const ViewRays& rays, int count,
                              std::mt19937& rng, int64_t& pairs) {
  const Box whole = brick_box_bounds(grid, {{0, 0, 0}, grid.bricks});
  const double scale = glm::length(whole.max) + glm::length(rays.eye);
  // Interiors only: a ray along a shared face or through an edge only touches.
  const double shrink = 1e-9 * scale;
  std::vector<Box> inner(rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    const Box b = brick_box_bounds(grid, rows[r]);
    inner[r] = {b.min + shrink, b.max - shrink};
  }
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss;
  std::uniform_int_distribution<int> line(0, 1 << 20);
  pairs = 0;
  std::vector<std::pair<double, size_t>> hits;
  for (int i = 0; i < count; ++i) {
    // Aim at a point of the grid's box, on a grid line in some coordinates now and then.
    glm::dvec3 target = whole.min + glm::dvec3(unit(rng), unit(rng), unit(rng)) * whole.extent();
    for (int a = 0; a < 3; ++a)
      if (i % (3 + a) == 0) target[a] = grid.line(a, line(rng) % (grid.bricks[a] + 1));
    Ray ray;
    if (rays.perspective) {
      // From the eye: at the target, or (every third ray) close to an axis,
      // where a ray runs along a line of bricks and meets several rows of it.
      glm::dvec3 toward = target - rays.eye;
      if (i % 3 == 2) {
        toward = glm::dvec3(gauss(rng), gauss(rng), gauss(rng)) * 0.1;
        toward[i % 9 / 3] = i % 2 ? 1.0 : -1.0;
      }
      if (toward == glm::dvec3(0.0)) continue;
      ray = {rays.eye, glm::normalize(toward)};
    } else {
      ray = {target - rays.direction * 4.0 * scale, rays.direction};
    }
    hits.clear();
    for (size_t r = 0; r < rows.size(); ++r) {
      const std::optional<RayInterval> t = intersect_ray_box(ray, inner[r]);
      if (t && t->t_exit > t->t_enter) hits.emplace_back(t->t_enter, r);
    }
    std::sort(hits.begin(), hits.end());
    for (size_t h = 1; h < hits.size(); ++h, ++pairs) {
      if (hits[h - 1].second < hits[h].second) continue;
      const BrickBox &a = rows[hits[h - 1].second], &b = rows[hits[h].second];
      std::ostringstream problem;
      problem << "a ray from (" << ray.origin.x << ", " << ray.origin.y << ", " << ray.origin.z << ") along ("
              << ray.direction.x << ", " << ray.direction.y << ", " << ray.direction.z << ") meets row x " << a.lo.x
              << ".." << a.hi.x << " y " << a.lo.y << " z " << a.lo.z << " before row x " << b.lo.x << ".." << b.hi.x
              << " y " << b.lo.y << " z " << b.lo.z << ", sorted after it";
      return problem.str();
    }
  }
  return "";
}

TEST(Slabs, NoRayMeetsRowsAgainstTheirSortedOrder) {
  std::mt19937 rng(33);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss;
  int64_t checked = 0;
  for (int trial = 0; trial < 9; ++trial) {
    const BrickGrid grid = random_grid(rng);
    const std::vector<uint8_t> occupied = random_occupancy(grid, std::array{0.3, 0.6, 0.85}[size_t(trial % 3)], rng);
    const int axis = trial % 3;
    const std::vector<BrickBox> merged = merge_brick_rows(grid, occupied, axis);
    const Box whole = brick_box_bounds(grid, {{0, 0, 0}, grid.bricks});
    std::vector<ViewRays> views;
    for (const glm::dvec3 d :
         {glm::dvec3(1, 0, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, -1, 0), glm::dvec3(0, 0, 1),
          glm::dvec3(0, 0, -1), glm::dvec3(1, 1, 0), glm::dvec3(0, -1, 2), glm::dvec3(-3, 0, 1)})
      views.push_back({glm::normalize(d)});
    for (int r = 0; r < 4; ++r) views.push_back({glm::normalize(glm::dvec3(gauss(rng), gauss(rng), gauss(rng)))});
    auto random_point = [&](double grow) {
      return whole.center() + (glm::dvec3(unit(rng), unit(rng), unit(rng)) - 0.5) * whole.extent() * grow;
    };
    auto grid_node = [&]() {
      glm::ivec3 node;
      for (int a = 0; a < 3; ++a) node[a] = int(unit(rng) * (grid.bricks[a] + 1));
      return grid.node(node.x, node.y, node.z);
    };
    auto eye = [](const glm::dvec3& e) { return ViewRays{{0.0, 0.0, -1.0}, true, e}; };
    // Eyes outside (near and far), inside, on a grid line inside and outside
    // the grid, at a node and on the grid's face.
    glm::dvec3 outside;
    do outside = random_point(3.0);
    while (whole.contains(outside));
    views.push_back(eye(outside));
    views.push_back(
        eye(whole.center() + glm::normalize(glm::dvec3(gauss(rng), gauss(rng), gauss(rng))) * 50.0 * whole.radius()));
    views.push_back(eye(random_point(1.0)));
    views.push_back(eye(random_point(1.0)));
    glm::dvec3 on_line = random_point(1.0), node = grid_node();
    on_line.x = node.x;
    on_line.y = node.y;
    views.push_back(eye(on_line));
    on_line.z = whole.max.z + 2.0;
    views.push_back(eye(on_line));
    views.push_back(eye(grid_node()));
    glm::dvec3 on_face = random_point(1.0);
    on_face.y = whole.min.y;
    views.push_back(eye(on_face));
    for (size_t v = 0; v < views.size(); ++v) {
      SCOPED_TRACE("trial " + std::to_string(trial) + " view " + std::to_string(v) + " rows along " +
                   std::to_string(axis));
      std::vector<BrickBox> rows = merged;
      sort_rows_front_to_back(grid, rows, views[v], axis);
      // A permutation of the rows.
      ASSERT_EQ(rows.size(), merged.size());
      auto less = [&](const BrickBox& a, const BrickBox& b) {
        return grid.index(a.lo.x, a.lo.y, a.lo.z) < grid.index(b.lo.x, b.lo.y, b.lo.z);
      };
      std::vector<BrickBox> sorted = rows, expected = merged;
      std::sort(sorted.begin(), sorted.end(), less);
      std::sort(expected.begin(), expected.end(), less);
      for (size_t r = 0; r < sorted.size(); ++r)
        ASSERT_TRUE(sorted[r].lo == expected[r].lo && sorted[r].hi == expected[r].hi);
      int64_t pairs = 0;
      ASSERT_EQ(ray_order_problem(grid, rows, views[v], 2000, rng, pairs), "");
      checked += pairs;
    }
  }
  EXPECT_GT(checked, 200000) << "rays that meet few rows check little";
}

TEST(Slabs, RowsRunAlongTheImagesHorizontal) {
  EXPECT_EQ(row_axis({1.0, 0.0, 0.0}), 0);
  EXPECT_EQ(row_axis({0.0, -1.0, 0.0}), 1);
  EXPECT_EQ(row_axis(glm::normalize(glm::dvec3(0.5, 0.2, -0.8))), 2);
}

// The check has teeth: the rows in storage order (z, then y, then x
// ascending) contradict rays looking down -x, and the reverse of the sorted
// order contradicts every view.
TEST(Slabs, RayOrderCheckCatchesAWrongOrder) {
  std::mt19937 rng(44);
  const BrickGrid grid = make_brick_grid({40, 40, 40}, {1.0, 1.0, 1.0}, 8);
  std::vector<uint8_t> occupied(size_t(grid.count()), 0);
  for (int j = 0; j < 5; ++j)
    for (int x : {0, 2, 4}) occupied[size_t(grid.index(x, j, 2))] = 1;
  std::vector<BrickBox> rows = merge_brick_rows(grid, occupied);
  int64_t pairs = 0;
  EXPECT_NE(ray_order_problem(grid, rows, ViewRays{{-1.0, 0.0, 0.0}}, 50, rng, pairs), "");
  const ViewRays view{{0.0, 0.0, -1.0}, true, {-30.0, 17.0, 19.0}};
  sort_rows_front_to_back(grid, rows, view);
  EXPECT_EQ(ray_order_problem(grid, rows, view, 200, rng, pairs), "");
  EXPECT_GT(pairs, 0);
  std::reverse(rows.begin(), rows.end());
  EXPECT_NE(ray_order_problem(grid, rows, view, 200, rng, pairs), "");
}

}  // namespace
}  // namespace lamina
