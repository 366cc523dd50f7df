#include "lamina/distributed/decomposition.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace lamina {
namespace {

// The weight of each brick slice of `box` along `axis` (one entry per brick
// index from box.lo[axis] to box.hi[axis]).
std::vector<double> slice_weights(const BrickGrid& grid, const std::vector<double>& brick_weight, const BrickBox& box,
                                  int axis) {
  std::vector<double> weights(size_t(std::max(box.hi[axis] - box.lo[axis], 0)), 0.0);
  for (int k = box.lo.z; k < box.hi.z; ++k)
    for (int j = box.lo.y; j < box.hi.y; ++j)
      for (int i = box.lo.x; i < box.hi.x; ++i) {
        const glm::ivec3 b(i, j, k);
        weights[size_t(b[axis] - box.lo[axis])] += brick_weight[size_t(grid.index(i, j, k))];
      }
  return weights;
}

struct Split {
  int axis = -1;
  int plane = 0;
  double cost = INFINITY;  // the larger weight per rank of the two sides
};

// The best plane along `axis` to give `lower_ranks` ranks the lower side and
// `upper_ranks` the upper: the one minimising the larger per-rank weight.
Split best_split(const std::vector<double>& weights, const BrickBox& box, int axis, int lower_ranks, int upper_ranks,
                 int align) {
  Split best;
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
  double below = 0;
  for (size_t s = 1; s < weights.size(); ++s) {
    below += weights[s - 1];
    if ((box.lo[axis] + int(s)) % align != 0) continue;
    const double cost = std::max(below / lower_ranks, (total - below) / upper_ranks);
    if (cost < best.cost) best = {axis, box.lo[axis] + int(s), cost};
  }
  return best;
}

struct Builder {
  const BrickGrid& grid;
  std::vector<double> brick_weight;
  glm::ivec3 align{1};
  Decomposition out;

  double weight_of(const BrickBox& box) const {
    double w = 0;
    for (int k = box.lo.z; k < box.hi.z; ++k)
      for (int j = box.lo.y; j < box.hi.y; ++j)
        for (int i = box.lo.x; i < box.hi.x; ++i) w += brick_weight[size_t(grid.index(i, j, k))];
    return w;
  }

  // Builds the subtree for ranks [first_rank, first_rank + ranks) over `box`; returns its node index.
  int build(const BrickBox& box, int first_rank, int ranks) {
    const int index = int(out.nodes.size());
    out.nodes.push_back(KdNode{box});
    if (ranks == 1) {
      out.nodes[size_t(index)].rank = first_rank;
      out.rank_boxes[size_t(first_rank)] = box;
      out.rank_weights[size_t(first_rank)] = weight_of(box);
      return index;
    }
    const int lower_ranks = ranks / 2;
    const int upper_ranks = ranks - lower_ranks;
    Split chosen;
    for (int axis = 0; axis < 3; ++axis) {
      const Split s = best_split(slice_weights(grid, brick_weight, box, axis), box, axis, lower_ranks, upper_ranks,
                                 std::max(align[axis], 1));
      const auto side = [&](int a) { return a < 0 ? -1 : box.hi[a] - box.lo[a]; };
      // Relative tolerance so that float noise in the sums does not pick a thin axis.
      if (s.axis >= 0 && (s.cost < chosen.cost * (1 - 1e-12) ||
                          (s.cost <= chosen.cost * (1 + 1e-12) && side(axis) > side(chosen.axis))))
        chosen = s;
    }
    BrickBox lower = box, upper = box;
    if (chosen.axis < 0) {
      // A single brick (or none) cannot be cut: it goes to the lower half's
      // first rank, the others get an empty box at its upper corner.
      upper.lo = box.hi;
      upper.hi = box.hi;
      out.nodes[size_t(index)].axis = 0;
      out.nodes[size_t(index)].split = box.hi.x;
    } else {
      lower.hi[chosen.axis] = chosen.plane;
      upper.lo[chosen.axis] = chosen.plane;
      out.nodes[size_t(index)].axis = chosen.axis;
      out.nodes[size_t(index)].split = chosen.plane;
    }
    const int lower_node = build(lower, first_rank, lower_ranks);
    const int upper_node = build(upper, first_rank + lower_ranks, upper_ranks);
    out.nodes[size_t(index)].lower = lower_node;
    out.nodes[size_t(index)].upper = upper_node;
    return index;
  }
};

}  // namespace

Decomposition decompose_bricks(const BrickGrid& grid, const std::vector<uint8_t>& occupied,
                               const DecompositionParams& params) {
  Builder builder{grid, std::vector<double>(size_t(grid.count()), params.empty_brick_weight), params.align, {}};
  for (size_t b = 0; b < builder.brick_weight.size() && b < occupied.size(); ++b)
    if (occupied[b]) builder.brick_weight[b] = 1.0;
  const int ranks = std::max(params.ranks, 1);
  builder.out.rank_boxes.assign(size_t(ranks), BrickBox{});
  builder.out.rank_weights.assign(size_t(ranks), 0.0);
  builder.build(BrickBox{glm::ivec3(0), grid.bricks}, 0, ranks);
  return builder.out;
}

DecompositionParams chunked_decomposition(int ranks, const glm::ivec3& chunk_dims, int brick_size) {
  DecompositionParams params{.ranks = ranks, .empty_brick_weight = 1.0};
  for (int a = 0; a < 3; ++a)
    if (brick_size > 0 && chunk_dims[a] % brick_size == 0) params.align[a] = std::max(chunk_dims[a] / brick_size, 1);
  return params;
}

std::vector<int> ranks_front_to_back(const Decomposition& decomposition, const BrickGrid& grid, bool perspective,
                                     const glm::dvec3& eye, const glm::dvec3& view_direction) {
  std::vector<int> order, empty;
  // Depth-first, nearer child first. The nearer side of a split plane is the
  // eye's side in perspective, and the side rays start on orthographically.
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const KdNode& node = decomposition.nodes[size_t(stack.back())];
    stack.pop_back();
    if (node.rank >= 0) {
      (brick_count(node.box) == 0 ? empty : order).push_back(node.rank);
      continue;
    }
    const double plane = grid.line(node.axis, node.split);
    const bool lower_first = perspective ? eye[node.axis] < plane : view_direction[node.axis] > 0;
    stack.push_back(lower_first ? node.upper : node.lower);
    stack.push_back(lower_first ? node.lower : node.upper);
  }
  order.insert(order.end(), empty.begin(), empty.end());
  return order;
}

double imbalance(const std::vector<double>& weights) {
  if (weights.empty()) return 1;
  const double mean = std::accumulate(weights.begin(), weights.end(), 0.0) / double(weights.size());
  return mean > 0 ? *std::max_element(weights.begin(), weights.end()) / mean : 1;
}

}  // namespace lamina
