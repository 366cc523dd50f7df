// The k-d decomposition of the brick grid: a partition, balanced by the work
// the transfer function leaves, and a visibility order no ray contradicts.
#include "lamina/distributed/decomposition.h"

#include <gtest/gtest.h>

#include <random>

#include "lamina/geometry/box.h"

namespace lamina {
namespace {

// A ball of non-empty bricks off the grid's centre, the rest empty.
std::vector<uint8_t> ball_occupancy(const BrickGrid& grid, const glm::dvec3& centre, double radius) {
  std::vector<uint8_t> occupied(size_t(grid.count()), 0);
  for (int k = 0; k < grid.bricks.z; ++k)
    for (int j = 0; j < grid.bricks.y; ++j)
      for (int i = 0; i < grid.bricks.x; ++i)
        occupied[size_t(grid.index(i, j, k))] = glm::length(glm::dvec3(i, j, k) + 0.5 - centre) < radius;
  return occupied;
}

TEST(Decomposition, BoxesPartitionTheGrid) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 60; ++trial) {
    const glm::ivec3 dims(1 + int(rng() % 90), 1 + int(rng() % 70), 1 + int(rng() % 50));
    const BrickGrid grid = make_brick_grid(dims, glm::dvec3(1.0), 8);
    std::vector<uint8_t> occupied(size_t(grid.count()));
    for (uint8_t& o : occupied) o = rng() % 3 == 0;
    const int ranks = 1 + int(rng() % 9);
    const Decomposition d = decompose_bricks(grid, occupied, {.ranks = ranks});
    ASSERT_EQ(d.rank_boxes.size(), size_t(ranks));
    int64_t total = 0;
    for (const BrickBox& b : d.rank_boxes) total += brick_count(b);
    EXPECT_EQ(total, grid.count()) << "trial " << trial;
    for (int k = 0; k < grid.bricks.z; ++k)
      for (int j = 0; j < grid.bricks.y; ++j)
        for (int i = 0; i < grid.bricks.x; ++i) {
          int owners = 0;
          for (const BrickBox& b : d.rank_boxes) owners += contains(b, {i, j, k});
          ASSERT_EQ(owners, 1) << "brick " << i << "," << j << "," << k << " trial " << trial;
        }
  }
}

TEST(Decomposition, BalancesNonEmptyBricksNotVolume) {
  // 40^3 bricks, a ball in one corner: splitting by volume would give most
  // ranks nothing to render.
  const BrickGrid grid = make_brick_grid({320, 320, 320}, glm::dvec3(1.0), 8);
  const std::vector<uint8_t> occupied = ball_occupancy(grid, {12, 14, 10}, 9);
  for (int ranks : {2, 3, 4, 7, 8}) {
    const Decomposition d = decompose_bricks(grid, occupied, {.ranks = ranks});
    std::vector<double> work(size_t(ranks), 0);
    for (int r = 0; r < ranks; ++r)
      for (size_t b = 0; b < occupied.size(); ++b) {
        const glm::ivec3 p(int(b % grid.bricks.x), int(b / grid.bricks.x % grid.bricks.y),
                           int(b / (int64_t(grid.bricks.x) * grid.bricks.y)));
        if (occupied[b] && contains(d.rank_boxes[size_t(r)], p)) work[size_t(r)] += 1;
      }
    EXPECT_LE(imbalance(work), 1.2) << ranks << " ranks";
    EXPECT_LE(imbalance(d.rank_weights), 1.2) << ranks << " ranks";
  }
}

// A chunked file (chunks of 32 x 16 x 24 samples over bricks of 8): every
// split plane lies on a chunk boundary, and the ranks get equal shares of
// the chunks whatever the content (a ball in one corner).
TEST(Decomposition, AChunkedFileSplitsOnChunkBoundariesIntoEqualShares) {
  const BrickGrid grid = make_brick_grid({256, 192, 240}, glm::dvec3(1.0), 8);  // 8 x 12 x 10 chunks
  const std::vector<uint8_t> occupied = ball_occupancy(grid, {6, 5, 4}, 5);
  const glm::ivec3 chunk(32, 16, 24);
  const DecompositionParams params = chunked_decomposition(4, chunk, 8);
  EXPECT_EQ(params.align, glm::ivec3(4, 2, 3));
  EXPECT_EQ(chunked_decomposition(4, {20, 16, 24}, 8).align, glm::ivec3(1, 2, 3));  // 20 is no whole number of bricks
  const Decomposition d = decompose_bricks(grid, occupied, params);
  for (const KdNode& node : d.nodes)
    if (node.rank < 0) {
      EXPECT_EQ(node.split % params.align[node.axis], 0) << "axis " << node.axis << " plane " << node.split;
    }
  for (const BrickBox& b : d.rank_boxes) EXPECT_EQ(brick_count(b), grid.count() / 4);
}

TEST(Decomposition, MoreRanksThanBricksLeavesSomeEmpty) {
  const BrickGrid grid = make_brick_grid({16, 8, 8}, glm::dvec3(1.0), 8);  // 2 bricks
  const Decomposition d = decompose_bricks(grid, {1, 1}, {.ranks = 7});
  int owning = 0;
  for (const BrickBox& b : d.rank_boxes) owning += brick_count(b) > 0;
  EXPECT_EQ(owning, 2);
  const std::vector<int> order = ranks_front_to_back(d, grid, false, {}, {0, 0, -1});
  ASSERT_EQ(order.size(), 7u);
  EXPECT_GT(brick_count(d.rank_boxes[size_t(order[0])]), 0);
  EXPECT_GT(brick_count(d.rank_boxes[size_t(order[1])]), 0);
}

// Every ray meets the ranks' boxes in an order that agrees with
// ranks_front_to_back: walking the ray, the rank position never decreases.
TEST(Decomposition, FrontToBackOrderHoldsAlongEveryRay) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const glm::ivec3 dims(70, 45, 33);
  const glm::dvec3 spacing(1.0, 1.5, 2.0);
  const BrickGrid grid = make_brick_grid(dims, spacing, 8);
  const Box volume_box{glm::dvec3(0), glm::dvec3(dims) * spacing};
  std::vector<uint8_t> occupied(size_t(grid.count()));
  for (uint8_t& o : occupied) o = rng() % 2;
  int checked = 0;
  for (int ranks : {2, 3, 4, 5, 7}) {
    const Decomposition d = decompose_bricks(grid, occupied, {.ranks = ranks});
    const auto rank_at = [&](const glm::dvec3& p) {
      const glm::ivec3 b = glm::ivec3(glm::floor(p / (spacing * double(grid.brick_size))));
      for (int r = 0; r < ranks; ++r)
        if (contains(d.rank_boxes[size_t(r)], b)) return r;
      return -1;
    };
    for (int view = 0; view < 200; ++view) {
      const bool perspective = view % 2 == 0;
      // Eyes outside and inside the box.
      const glm::dvec3 eye = volume_box.center() + glm::dvec3(u(rng), u(rng), u(rng)) * volume_box.extent() *
                                                        (view % 4 < 2 ? 1.5 : 0.45);
      const glm::dvec3 view_dir = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
      const std::vector<int> order = ranks_front_to_back(d, grid, perspective, eye, view_dir);
      std::vector<int> position(static_cast<size_t>(ranks));
      for (size_t i = 0; i < order.size(); ++i) position[size_t(order[i])] = int(i);
      for (int ray = 0; ray < 20; ++ray) {
        const glm::dvec3 target = volume_box.min + glm::dvec3((u(rng) + 1) / 2, (u(rng) + 1) / 2, (u(rng) + 1) / 2) *
                                                       volume_box.extent();
        const Ray r{perspective ? eye : target - 3 * volume_box.radius() * view_dir,
                    perspective ? glm::normalize(target - eye) : view_dir};
        const auto hit = intersect_ray_box(r, volume_box);
        if (!hit) continue;
        int last = -1;
        for (int s = 0; s <= 400; ++s) {
          const glm::dvec3 p = r.at(hit->t_enter + (hit->t_exit - hit->t_enter) * (s + 0.5) / 401.0);
          const int owner = rank_at(p);
          if (owner < 0) continue;
          ASSERT_GE(position[size_t(owner)], last) << ranks << " ranks, view " << view;
          last = position[size_t(owner)];
        }
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

}  // namespace
}  // namespace lamina
