// Sort-last data-parallel rendering, the part without MPI or GL: how the
// brick grid is cut among ranks, and in which order their images composite.
//
// The grid is cut by a k-d tree of axis-aligned planes on brick boundaries
// into one convex box of whole bricks per rank. Each rank renders the sample
// points inside its box (exactly as empty-space skipping owns them per
// brick), with the global camera, lattice and volume box, so every ray's
// pieces over all ranks add up to its chord. Two boxes on either side of a
// split plane are separated by it, so for any eye one of them is wholly in
// front along every ray that meets both: walking the tree, nearer child
// first, gives a visibility order of the ranks that holds for every pixel.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "lamina/geometry/bricks.h"

namespace lamina {

struct DecompositionParams {
  int ranks = 1;
  // What a brick costs to render and to read. Bricks the transfer function
  // leaves empty are read and skipped, never sampled: they weigh
  // empty_brick_weight of a non-empty one, which also lets a wholly empty
  // region split by volume.
  double empty_brick_weight = 1e-3;
  // Split planes only at multiples of `align` bricks along each axis (the
  // box's faces stay where they are): a chunked file's chunk boundaries, so
  // that a rank decodes only the chunks its box and its ghosts touch.
  glm::ivec3 align{1};
};

// DecompositionParams for a file stored in chunks of `chunk_dims` samples
// over a grid of `brick_size` bricks: splits on chunk boundaries where the
// chunk is a whole number of bricks, and every brick weighing the same
// (reading a chunk costs its decode whatever the transfer function leaves
// of it), so that each rank decodes an equal share of the chunks.
DecompositionParams chunked_decomposition(int ranks, const glm::ivec3& chunk_dims, int brick_size);

// A node of the k-d tree: a leaf holds one rank's box; an inner node splits
// its box at brick line `split` along `axis` into `lower` (below) and `upper`.
struct KdNode {
  BrickBox box;
  int axis = -1;    // -1 at a leaf
  int split = 0;    // brick index of the split plane
  int lower = -1;   // node indices
  int upper = -1;
  int rank = -1;    // at a leaf
};

struct Decomposition {
  std::vector<KdNode> nodes;           // nodes[0] is the root
  std::vector<BrickBox> rank_boxes;    // per rank; an empty box (lo == hi on an axis) owns nothing
  std::vector<double> rank_weights;    // per rank, in DecompositionParams' units
};

// Cuts `grid` among params.ranks ranks. `occupied` holds one flag per brick
// (BrickGrid::index; non-zero = non-empty under the transfer function). Each
// split divides the ranks in two halves (the lower half gets the smaller
// when odd) and puts the plane where the weight per rank on both sides is
// closest to equal; the axis is the one whose best plane balances best
// (ties: the longest box side, in bricks). With more ranks than bricks along every
// axis, the ranks left over get empty boxes.
Decomposition decompose_bricks(const BrickGrid& grid, const std::vector<uint8_t>& occupied,
                               const DecompositionParams& params);

// The ranks front to back for an eye at `eye` (perspective) or looking along
// `view_direction` (orthographic), both in the volume's frame (the frame of
// BrickGrid::line). Ranks with empty boxes come last.
std::vector<int> ranks_front_to_back(const Decomposition& decomposition, const BrickGrid& grid, bool perspective,
                                     const glm::dvec3& eye, const glm::dvec3& view_direction);

// max / mean of the ranks' weights (1 is perfect balance).
double imbalance(const std::vector<double>& weights);

}  // namespace lamina
