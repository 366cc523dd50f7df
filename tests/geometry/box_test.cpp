// Boxes and the exact ray/box intersection.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <random>

#include "lamina/geometry/box.h"

namespace lamina {
namespace {

const Box kBox{glm::dvec3(-1.0, 0.0, 2.0), glm::dvec3(3.0, 1.0, 8.0)};

TEST(BoxTest, CenterExtentRadiusContains) {
  EXPECT_EQ(kBox.center(), glm::dvec3(1.0, 0.5, 5.0));
  EXPECT_EQ(kBox.extent(), glm::dvec3(4.0, 1.0, 6.0));
  EXPECT_DOUBLE_EQ(kBox.radius(), 0.5 * std::sqrt(16.0 + 1.0 + 36.0));
  EXPECT_TRUE(kBox.contains({3.0, 1.0, 8.0}));
  EXPECT_FALSE(kBox.contains({3.0 + 1e-9, 0.5, 5.0}));
  EXPECT_TRUE(kBox.contains({3.0 + 1e-9, 0.5, 5.0}, 1e-6));
}

TEST(BoxTest, AxisRayThroughTheBox) {
  const Ray ray{{1.0, 0.5, 20.0}, {0.0, 0.0, -1.0}};
  const auto hit = intersect_ray_box(ray, kBox);
  ASSERT_TRUE(hit);
  EXPECT_DOUBLE_EQ(hit->t_enter, 12.0);
  EXPECT_DOUBLE_EQ(hit->t_exit, 18.0);
}

TEST(BoxTest, ZeroDirectionComponentsNeedNoDivision) {
  // Inside the x and y slabs, parallel to them: a hit.
  EXPECT_TRUE(intersect_ray_box({{0.0, 0.5, 0.0}, {0.0, 0.0, 1.0}}, kBox));
  // Outside the x slab, parallel to it: a miss, whatever the other axes do.
  EXPECT_FALSE(intersect_ray_box({{-2.0, 0.5, 0.0}, {0.0, 0.0, 1.0}}, kBox));
  EXPECT_FALSE(intersect_ray_box({{0.0, 1.5, 0.0}, {0.0, 0.0, 1.0}}, kBox));
  // Exactly on a face plane counts as inside (closed box).
  const auto on_face = intersect_ray_box({{3.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}, kBox);
  ASSERT_TRUE(on_face);
  EXPECT_DOUBLE_EQ(on_face->t_enter, 2.0);
  EXPECT_DOUBLE_EQ(on_face->t_exit, 8.0);
}

TEST(BoxTest, RayStartingInsideAndBehind) {
  const auto inside = intersect_ray_box({{1.0, 0.5, 5.0}, {0.0, 0.0, 1.0}}, kBox);
  ASSERT_TRUE(inside);
  EXPECT_DOUBLE_EQ(inside->t_enter, 0.0);
  EXPECT_DOUBLE_EQ(inside->t_exit, 3.0);
  // The box lies behind the origin: no hit for t >= 0.
  EXPECT_FALSE(intersect_ray_box({{1.0, 0.5, 10.0}, {0.0, 0.0, 1.0}}, kBox));
  // t_min clips the interval.
  const auto clipped = intersect_ray_box({{1.0, 0.5, 0.0}, {0.0, 0.0, 1.0}}, kBox, 4.0);
  ASSERT_TRUE(clipped);
  EXPECT_DOUBLE_EQ(clipped->t_enter, 4.0);
  EXPECT_DOUBLE_EQ(clipped->t_exit, 8.0);
  EXPECT_FALSE(intersect_ray_box({{1.0, 0.5, 0.0}, {0.0, 0.0, 1.0}}, kBox, 9.0));
}

TEST(BoxTest, ObliqueRaysAgreeWithMarching) {
  // Random rays: the interval's end points lie on the box surface, its
  // midpoint inside, and a miss has no point inside along a fine march.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (int n = 0; n < 400; ++n) {
    const glm::dvec3 origin = kBox.center() + 8.0 * glm::dvec3(u(rng), u(rng), u(rng));
    const glm::dvec3 target = kBox.center() + 3.0 * glm::dvec3(u(rng), u(rng), u(rng));
    const Ray ray{origin, glm::normalize(target - origin)};
    const auto hit = intersect_ray_box(ray, kBox);
    if (hit) {
      ++hits;
      EXPECT_LE(hit->t_enter, hit->t_exit);
      EXPECT_TRUE(kBox.contains(ray.at(hit->t_enter), 1e-9));
      EXPECT_TRUE(kBox.contains(ray.at(hit->t_exit), 1e-9));
      EXPECT_TRUE(kBox.contains(ray.at(0.5 * (hit->t_enter + hit->t_exit))));
      if (hit->t_enter > 0) {
        EXPECT_FALSE(kBox.contains(ray.at(hit->t_enter - 1e-6)));
      }
      EXPECT_FALSE(kBox.contains(ray.at(hit->t_exit + 1e-6)));
    } else {
      for (double t = 0; t < 30; t += 1e-3) ASSERT_FALSE(kBox.contains(ray.at(t))) << "missed hit, ray " << n;
    }
  }
  EXPECT_GT(hits, 50);
  EXPECT_LT(hits, 400);
}

}  // namespace
}  // namespace lamina
