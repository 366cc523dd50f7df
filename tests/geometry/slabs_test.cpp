// Slabs for slice3d (geometry/slabs.h), checked against their contracts by
// sampling: a slab's polygon holds the projection of every sample of the box
// on its planes with the margin to spare and nothing beyond the grown box's
// projection.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "lamina/geometry/slabs.h"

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

}  // namespace
}  // namespace lamina
