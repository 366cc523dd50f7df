// The boxes slice3d draws (geometry/brick_tree.h): the leaves of the tree
// hold every occupied brick once, lie in one page each, take in empty
// bricks only where the cost model says so, and no ray meets two of them
// against their order, for orthographic views and eyes anywhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>
#include <sstream>

#include "lamina/geometry/brick_tree.h"

namespace lamina {
namespace {

// A grid of 1..12 bricks along x (long runs, some several bricks each side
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

// Shoots `count` rays of `rays` through the grid and checks that each meets
// the interiors of the boxes in their list order: returns the first ray that
// does not (empty when none) and counts in `pairs` the consecutive pairs of
// boxes met (how much was checked).
std::string ray_order_problem(const BrickGrid& grid, const std::vector<BrickBox>& boxes, const ViewRays& rays, int count,
                              std::mt19937& rng, int64_t& pairs) {
  const Box whole = brick_box_bounds(grid, {{0, 0, 0}, grid.bricks});
  const double scale = glm::length(whole.max) + glm::length(rays.eye);
  // Interiors only: a ray along a shared face or through an edge only touches.
  const double shrink = 1e-9 * scale;
  std::vector<Box> inner(boxes.size());
  for (size_t r = 0; r < boxes.size(); ++r) {
    const Box b = brick_box_bounds(grid, boxes[r]);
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
      // where a ray runs along a line of bricks and meets several boxes of it.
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
    for (size_t r = 0; r < boxes.size(); ++r) {
      const std::optional<RayInterval> t = intersect_ray_box(ray, inner[r]);
      if (t && t->t_exit > t->t_enter) hits.emplace_back(t->t_enter, r);
    }
    std::sort(hits.begin(), hits.end());
    for (size_t h = 1; h < hits.size(); ++h, ++pairs) {
      if (hits[h - 1].second < hits[h].second) continue;
      const BrickBox &a = boxes[hits[h - 1].second], &b = boxes[hits[h].second];
      std::ostringstream problem;
      problem << "a ray from (" << ray.origin.x << ", " << ray.origin.y << ", " << ray.origin.z << ") along ("
              << ray.direction.x << ", " << ray.direction.y << ", " << ray.direction.z << ") meets box x " << a.lo.x
              << ".." << a.hi.x << " y " << a.lo.y << " z " << a.lo.z << " before box x " << b.lo.x << ".." << b.hi.x
              << " y " << b.lo.y << " z " << b.lo.z << ", sorted after it";
      return problem.str();
    }
  }
  return "";
}

// Per brick, how many leaves hold it; fails on a leaf outside the grid.
std::vector<int> leaf_cover(const BrickGrid& grid, const std::vector<BrickBox>& leaves) {
  std::vector<int> covered(size_t(grid.count()), 0);
  for (const BrickBox& b : leaves) {
    EXPECT_TRUE(glm::all(glm::greaterThanEqual(b.lo, glm::ivec3(0))) && glm::all(glm::lessThanEqual(b.hi, grid.bricks)));
    EXPECT_GT(brick_count(b), 0);
    for (int k = b.lo.z; k < b.hi.z; ++k)
      for (int j = b.lo.y; j < b.hi.y; ++j)
        for (int i = b.lo.x; i < b.hi.x; ++i) ++covered[size_t(grid.index(i, j, k))];
  }
  return covered;
}

TEST(BrickTree, LeavesHoldEveryOccupiedBrickOnceAndLieInOnePage) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 90; ++trial) {
    const BrickGrid grid = random_grid(rng);
    const double fill = std::array{0.0, 0.15, 0.4, 0.7, 0.95, 1.0}[size_t(trial % 6)];
    const std::vector<uint8_t> occupied = random_occupancy(grid, fill, rng);
    BrickTreeParams params;
    params.volume_cost = std::array{0.1, 0.5, 1e9}[size_t(trial / 6 % 3)];
    params.page_bricks = trial / 18 % 5;
    SCOPED_TRACE("trial " + std::to_string(trial) + " fill " + std::to_string(fill) + " pages of " +
                 std::to_string(params.page_bricks));
    const BrickTree tree = build_brick_tree(grid, occupied, params);
    const std::vector<BrickBox> leaves = leaves_front_to_back(grid, tree, ViewRays{});
    ASSERT_EQ(int64_t(leaves.size()), tree.leaves);
    const std::vector<int> covered = leaf_cover(grid, leaves);
    for (size_t b = 0; b < covered.size(); ++b) {
      ASSERT_LE(covered[b], 1) << "brick " << b << " in two leaves";
      if (occupied[b]) {
        ASSERT_EQ(covered[b], 1) << "occupied brick " << b << " in no leaf";
      }
      if (params.volume_cost == 1e9) {
        ASSERT_EQ(covered[b], int(occupied[b])) << "an empty brick drawn though empty bricks cost too much";
      }
    }
    if (params.page_bricks > 0)
      for (const BrickBox& b : leaves) {
        ASSERT_EQ(b.lo / params.page_bricks, (b.hi - 1) / params.page_bricks) << "a leaf across pages";
      }
    if (fill == 0.0) {
      EXPECT_TRUE(leaves.empty());
    }
    if (fill == 1.0 && params.page_bricks == 0) {
      EXPECT_EQ(leaves.size(), 1u) << "a full grid is one box";
    }
  }
}

// A block of 6^3 bricks with a hole of one brick and a second block far off:
// the hole costs less drawn than cut around, the gap between the blocks more.
TEST(BrickTree, EmptyBricksJoinALeafOnlyWhereThatCostsLess) {
  const BrickGrid grid = make_brick_grid({8 * 40, 8 * 6, 8 * 6}, {1.0, 1.0, 1.0}, 8);
  std::vector<uint8_t> occupied(size_t(grid.count()), 0);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i) {
        occupied[size_t(grid.index(i, j, k))] = 1;
        occupied[size_t(grid.index(34 + i, j, k))] = 1;
      }
  occupied[size_t(grid.index(2, 3, 3))] = 0;
  BrickTreeParams params;
  params.volume_cost = 0.5;
  const BrickTree tree = build_brick_tree(grid, occupied, params);
  std::vector<BrickBox> leaves = leaves_front_to_back(grid, tree, ViewRays{});
  ASSERT_EQ(leaves.size(), 2u);
  std::sort(leaves.begin(), leaves.end(), [](const BrickBox& a, const BrickBox& b) { return a.lo.x < b.lo.x; });
  EXPECT_EQ(leaves[0].lo, glm::ivec3(0));
  EXPECT_EQ(leaves[0].hi, glm::ivec3(6));
  EXPECT_EQ(leaves[1].lo, glm::ivec3(34, 0, 0));
  EXPECT_EQ(leaves[1].hi, glm::ivec3(40, 6, 6));
  // Drawn exactly, the hole splits the first block.
  params.volume_cost = 1e9;
  const BrickTree exact = build_brick_tree(grid, occupied, params);
  EXPECT_GT(exact.leaves, 3);
  const std::vector<int> covered = leaf_cover(grid, leaves_front_to_back(grid, exact, ViewRays{}));
  EXPECT_EQ(covered[size_t(grid.index(2, 3, 3))], 0);
}

TEST(BrickTree, NoRayMeetsLeavesAgainstTheirOrder) {
  std::mt19937 rng(33);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss;
  int64_t checked = 0;
  for (int trial = 0; trial < 9; ++trial) {
    const BrickGrid grid = random_grid(rng);
    const std::vector<uint8_t> occupied = random_occupancy(grid, std::array{0.3, 0.6, 0.85}[size_t(trial % 3)], rng);
    BrickTreeParams params;
    params.volume_cost = std::array{0.1, 0.5, 1e9}[size_t(trial / 3)];
    params.page_bricks = trial % 3;
    const BrickTree tree = build_brick_tree(grid, occupied, params);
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
      SCOPED_TRACE("trial " + std::to_string(trial) + " view " + std::to_string(v));
      const std::vector<BrickBox> leaves = leaves_front_to_back(grid, tree, views[v]);
      ASSERT_EQ(int64_t(leaves.size()), tree.leaves);
      int64_t pairs = 0;
      ASSERT_EQ(ray_order_problem(grid, leaves, views[v], 2000, rng, pairs), "");
      checked += pairs;
    }
  }
  EXPECT_GT(checked, 100000) << "rays that meet few leaves check little";
}

// The check has teeth: leaves in storage order contradict rays looking down
// -x, and the reverse of the tree's order contradicts the view it is for.
TEST(BrickTree, RayOrderCheckCatchesAWrongOrder) {
  std::mt19937 rng(44);
  const BrickGrid grid = make_brick_grid({40, 40, 40}, {1.0, 1.0, 1.0}, 8);
  std::vector<uint8_t> occupied(size_t(grid.count()), 0);
  for (int j = 0; j < 5; ++j)
    for (int x : {0, 2, 4}) occupied[size_t(grid.index(x, j, 2))] = 1;
  BrickTreeParams params;
  params.volume_cost = 1e9;
  const BrickTree tree = build_brick_tree(grid, occupied, params);
  std::vector<BrickBox> leaves = leaves_front_to_back(grid, tree, ViewRays{{1.0, 0.0, 0.0}});
  std::sort(leaves.begin(), leaves.end(), [](const BrickBox& a, const BrickBox& b) { return a.lo.x < b.lo.x; });
  int64_t pairs = 0;
  EXPECT_NE(ray_order_problem(grid, leaves, ViewRays{{-1.0, 0.0, 0.0}}, 50, rng, pairs), "");
  const ViewRays view{{0.0, 0.0, -1.0}, true, {-30.0, 17.0, 19.0}};
  leaves = leaves_front_to_back(grid, tree, view);
  EXPECT_EQ(ray_order_problem(grid, leaves, view, 200, rng, pairs), "");
  EXPECT_GT(pairs, 0);
  std::reverse(leaves.begin(), leaves.end());
  EXPECT_NE(ray_order_problem(grid, leaves, view, 200, rng, pairs), "");
}

}  // namespace
}  // namespace lamina
