// The boxes slice3d draws for the bricks it keeps (GL-free): a k-d tree over
// the brick grid whose leaves are boxes of bricks, nearly all of them
// occupied, and an order of the leaves that no ray contradicts.
//
// Why a tree: on llvmpipe a slab fragment costs about what a dozen samples
// cost (ray set-up, the ray/box interval, the blend, lanes idle at polygon
// edges and where neighbouring rays take different sample counts), so a
// frame of many small boxes spends half its time on fragments. Large boxes
// carry more samples per fragment. Boxes merged at will can overlap one
// another along rays in a cycle; the leaves of a k-d tree cannot: at each
// split the child on the eye's side comes first, for every ray.
//
// A leaf may hold empty bricks where drawing them costs less than the
// fragments more boxes would: leaf_cost below, a surface-area model of a
// box's fragments plus its volume's samples. Empty bricks are transparent,
// so their samples add nothing but float rounding to the image.
#pragma once

#include <cstdint>
#include <vector>

#include "lamina/geometry/bricks.h"
#include "lamina/geometry/slabs.h"

namespace lamina {

struct BrickTreeParams {
  // The cost of drawing a box of a x b x c bricks as one leaf, in units of
  // one brick face's fragments: box_cost + (ab + bc + ca) / 2 (a box's
  // projected area, averaged over view directions, is half its surface
  // area) + volume_cost * abc (its samples, transparent or not; or, where
  // the fragment drops a run's empty ends, what dropping them costs).
  // slice3d sets volume_cost (Slice3dRenderer::leaf_volume_cost). box_cost
  // is the fastest of the constants bench_skipping's frames were timed with
  // (docs/performance.md, "What was tried and not kept").
  double box_cost = 1.0;
  double volume_cost = 1.0;
  // > 0: every leaf lies inside one page of page_bricks^3 bricks (the
  // paged path samples each box from one page's slot).
  int page_bricks = 0;
};

struct BrickTree {
  struct Node {
    BrickBox box;        // the occupied bricks' bounds within the node's region
    int axis = -1;       // -1: a leaf, drawn as `box`; else split at brick line `split` on this axis
    int split = 0;
    int32_t below = -1;  // the children below and above the split (-1: none, it is empty)
    int32_t above = -1;
  };
  std::vector<Node> nodes;  // nodes[0] is the root; empty when no brick is occupied
  int64_t leaves = 0;
};

// The tree over `occupied` (one flag per brick, BrickGrid::index). Its leaves
// are disjoint, hold every occupied brick, and each lies in one page when
// params.page_bricks > 0.
BrickTree build_brick_tree(const BrickGrid& grid, const std::vector<uint8_t>& occupied,
                           const BrickTreeParams& params = {});

// The leaves in an order every ray of `rays` meets them in.
std::vector<BrickBox> leaves_front_to_back(const BrickGrid& grid, const BrickTree& tree, const ViewRays& rays);

// leaf_cost of BrickTreeParams for one box.
double leaf_cost(const BrickBox& box, const BrickTreeParams& params);

}  // namespace lamina
