// 10,000 random views of small anisotropic boxes: every slice polygon of every
// lattice plane keeps its invariants (convex, on its plane, inside the box,
// counter-clockwise about the normal, no repeated vertex), the lattice holds
// exactly the planes that cut the box, the polygon areas integrate to the box
// volume (Cavalieri), the triangle mesh matches the polygons, a perspective
// frame drops only the planes behind its near distance, and slice3d's slab
// polygons (runs of the frame's planes) cover every plane's polygon as seen
// along the rays.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "lamina/geometry/slabs.h"
#include "lamina/geometry/slicing.h"
#include "lamina/render/slice_frame.h"
#include "stress/stress_support.h"

namespace lamina {
namespace {

constexpr int kViews = 10000;

// The first vertex of a slab's planes' slice polygons whose ray misses the
// slab's cover polygon (plane `first`, counter-clockwise about +normal), or "".
std::string cover_problem(const std::vector<glm::dvec3>& cover, const Box& box, const SliceLattice& lattice,
                          int64_t first, int64_t last, const ViewRays& rays) {
  const glm::dvec3 n = lattice.normal;
  const double front = lattice.offset(first), scale = glm::length(box.max) + glm::length(rays.eye);
  for (const glm::dvec3& c : cover)
    if (std::abs(glm::dot(n, c) - front) > 1e-9 * scale) return "a cover vertex off plane first";
  for (int64_t k = first; k <= last; ++k)
    for (const glm::dvec3& p : slice_polygon(box, lattice.plane(k))) {
      const glm::dvec3 q = rays.perspective
                               ? rays.eye + (front - glm::dot(n, rays.eye)) / glm::dot(n, p - rays.eye) * (p - rays.eye)
                               : p - (glm::dot(n, p) - front) * n;
      if (cover.size() < 3) return "no cover polygon for plane " + std::to_string(k);
      for (size_t i = 0; i < cover.size(); ++i) {
        const glm::dvec3 a = cover[i], b = cover[(i + 1) % cover.size()];
        if (glm::dot(glm::cross(b - a, q - a), n) < -1e-9 * scale * scale)
          return "plane " + std::to_string(k) + " has a vertex outside the cover";
      }
    }
  return "";
}

// The first broken invariant of a polygon, or "".
std::string polygon_problem(const std::vector<glm::dvec3>& poly, const Box& box, const Plane& plane) {
  const double scale = glm::length(box.max);   // boxes start at 0
  if (poly.size() < 3 || poly.size() > 6) return std::to_string(poly.size()) + " vertices";
  for (size_t i = 0; i < poly.size(); ++i) {
    const glm::dvec3& p = poly[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return "a non-finite vertex";
    if (std::abs(glm::dot(plane.normal, p) - plane.offset) > 1e-9 * scale) return "a vertex off the plane";
    if (!box.contains(p, 1e-9 * scale)) return "a vertex outside the box";
    const glm::dvec3& q = poly[(i + 1) % poly.size()];
    const glm::dvec3& r = poly[(i + 2) % poly.size()];
    if (glm::length(q - p) <= 1e-12 * scale) return "a repeated vertex";
    // Convex and counter-clockwise about +normal: every turn is to the left.
    if (glm::dot(glm::cross(q - p, r - q), plane.normal) < -1e-12 * scale * scale) return "a right turn (not convex/CCW)";
  }
  if (!(polygon_area(poly, plane.normal) > 0)) return "non-positive area";
  return "";
}

TEST(PolygonStress, TenThousandRandomViewsKeepTheInvariants) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int64_t polygons = 0, slabs = 0, perspective_frames = 0, inside_frames = 0;
  double worst_cavalieri = 0;
  for (int view = 0; view < kViews; ++view) {
    const Volume volume = test::random_small_volume(rng, "box");
    const test::RandomView rv = test::random_view(volume, rng, 16, 16);
    const Camera world = make_volume_camera(volume, rv.params);
    const Camera camera = camera_in_volume_frame(world, volume);
    const Box box = volume.local_box();
    const glm::dvec3 n = camera.forward;
    const double smallest = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
    const double d = smallest / std::pow(2.0, -2 + 4 * unit(rng));   // 0.25 .. 4 samples per voxel
    SCOPED_TRACE("view " + std::to_string(view));
    ASSERT_NEAR(glm::length(n), 1.0, 1e-12);

    const SliceLattice lattice = make_slice_lattice(box, n, d);
    ASSERT_GE(lattice.count(), 1);
    // The lattice holds exactly the planes strictly inside the box's range along n.
    double lo = INFINITY, hi = -INFINITY;
    for (int c = 0; c < 8; ++c) {
      const glm::dvec3 corner((c & 1) ? box.max.x : 0, (c & 2) ? box.max.y : 0, (c & 4) ? box.max.z : 0);
      lo = std::min(lo, glm::dot(n, corner));
      hi = std::max(hi, glm::dot(n, corner));
    }
    const double margin = 1e-6 * d, slack = 1e-9 * (hi - lo);
    EXPECT_GT(lattice.offset(lattice.first), lo + margin - slack);
    EXPECT_LT(lattice.offset(lattice.last), hi - margin + slack);
    EXPECT_LE(lattice.offset(lattice.first - 1), lo + margin + slack);
    EXPECT_GE(lattice.offset(lattice.last + 1), hi - margin - slack);
    EXPECT_NEAR(extent_along(box, n), hi - lo, 1e-9 * (hi - lo));

    double area_sum = 0, max_area = 0;
    int64_t triangles = 0;
    for (int64_t k = lattice.first; k <= lattice.last; ++k) {
      const Plane plane = lattice.plane(k);
      const std::vector<glm::dvec3> poly = slice_polygon(box, plane);
      const std::string problem = polygon_problem(poly, box, plane);
      ASSERT_EQ(problem, "") << "plane " << k << " of [" << lattice.first << ", " << lattice.last << "], n ("
                             << n.x << ", " << n.y << ", " << n.z << "), d " << d;
      const double area = polygon_area(poly, n);
      area_sum += area;
      max_area = std::max(max_area, area);
      triangles += int64_t(poly.size()) - 2;
      ++polygons;
    }
    // Cavalieri: sum(area) d approximates the volume; the cross-section area
    // is unimodal in the offset (Brunn-Minkowski) and vanishes beyond the
    // box, so the sum is off by at most d * max area.
    const double volume_size = box.max.x * box.max.y * box.max.z;
    const double cavalieri = std::abs(area_sum * d - volume_size);
    EXPECT_LE(cavalieri, d * max_area * (1 + 1e-9)) << "sum " << area_sum * d << " volume " << volume_size;
    worst_cavalieri = std::max(worst_cavalieri, cavalieri / volume_size);

    SliceMesh mesh;
    append_slice_mesh(box, lattice, lattice.first, lattice.last, mesh);
    ASSERT_EQ(mesh.slices, lattice.count());
    ASSERT_EQ(mesh.triangles(), triangles);
    // Back to front: plane indices never increase along the buffer.
    for (size_t i = 1; i < mesh.vertices.size(); ++i) ASSERT_LE(mesh.vertices[i].w, mesh.vertices[i - 1].w);

    // A perspective frame keeps every plane beyond its near distance and drops the ones before it.
    const SliceFrame frame = plan_slice_frame(volume, world, n, d);
    EXPECT_GE(frame.lattice.first, lattice.first);
    EXPECT_EQ(frame.lattice.last, std::max(lattice.last, frame.lattice.first - 1));
    EXPECT_TRUE(std::isfinite(frame.near_distance) && std::isfinite(frame.far_distance));
    EXPECT_LT(frame.near_distance, frame.far_distance);
    if (rv.params.perspective) {
      ++perspective_frames;
      // Planes within kNearPlaneFraction of a sample distance from the eye are dropped (slice_frame.h).
      const double eye = glm::dot(n, camera.eye), drop = kNearPlaneFraction * d;
      EXPECT_LT(frame.near_distance, drop);
      if (frame.lattice.count() > 0) {
        EXPECT_GT(frame.lattice.offset(frame.lattice.first) - eye, drop - 1e-9 * hi);
      }
      if (rv.place == test::EyePlace::inside) {
        ++inside_frames;
        EXPECT_TRUE(box.contains(camera.eye, 1e-9 * hi));
      }
      if (frame.lattice.first > lattice.first) {   // a dropped plane lies before the near distance
        EXPECT_LE(frame.lattice.offset(frame.lattice.first - 1) - eye, drop + 1e-9 * hi);
      }
    } else {
      EXPECT_EQ(frame.lattice.first, lattice.first);
      EXPECT_EQ(frame.lattice.last, lattice.last);
    }

    // The frame's planes in slabs of 1 to 64, as slice3d draws them.
    const ViewRays rays{n, rv.params.perspective, camera.eye};
    const int64_t per_slab = 1 + int64_t(unit(rng) * 64);
    for (int64_t first = frame.lattice.first; first <= frame.lattice.last; first += per_slab) {
      const int64_t last = std::min(first + per_slab - 1, frame.lattice.last);
      const std::string problem =
          cover_problem(slab_cover_polygon(box, frame.lattice, first, last, rays, 0.0), box, frame.lattice, first,
                        last, rays);
      ASSERT_EQ(problem, "") << "slab [" << first << ", " << last << "], n (" << n.x << ", " << n.y << ", " << n.z
                             << "), d " << d << (rv.params.perspective ? ", perspective" : "");
      ++slabs;
    }
  }
  std::cout << kViews << " views, " << polygons << " polygons, " << slabs << " slabs, " << perspective_frames
            << " perspective ("
            << inside_frames << " from inside); worst Cavalieri error " << worst_cavalieri << " of the volume\n";
  EXPECT_GT(inside_frames, kViews / 5);
}

}  // namespace
}  // namespace lamina
