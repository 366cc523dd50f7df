#include "lamina/geometry/brick_tree.h"

#include <algorithm>
#include <utility>

namespace lamina {

namespace {

// Occupied-brick counts of any box in O(1): a summed-volume table, entry
// (i, j, k) the count of bricks [0, i) x [0, j) x [0, k). Unsigned arithmetic
// wraps, and the inclusion-exclusion sum is exact modulo 2^32, which holds
// any grid's count.
class OccupancyCounts {
 public:
  OccupancyCounts(const BrickGrid& grid, const std::vector<uint8_t>& occupied)
      : n_(grid.bricks + 1), table_(size_t(n_.x) * size_t(n_.y) * size_t(n_.z), 0) {
    for (int k = 1; k < n_.z; ++k)
      for (int j = 1; j < n_.y; ++j)
        for (int i = 1; i < n_.x; ++i)
          at(i, j, k) = uint32_t(occupied[size_t(grid.index(i - 1, j - 1, k - 1))] != 0) + at(i - 1, j, k) +
                        at(i, j - 1, k) + at(i, j, k - 1) - at(i - 1, j - 1, k) - at(i - 1, j, k - 1) -
                        at(i, j - 1, k - 1) + at(i - 1, j - 1, k - 1);
  }

  int64_t count(const BrickBox& b) const {
    if (brick_count(b) == 0) return 0;
    const glm::ivec3 &l = b.lo, &h = b.hi;
    return int64_t(uint32_t(get(h.x, h.y, h.z) - get(l.x, h.y, h.z) - get(h.x, l.y, h.z) - get(h.x, h.y, l.z) +
                            get(l.x, l.y, h.z) + get(l.x, h.y, l.z) + get(h.x, l.y, l.z) - get(l.x, l.y, l.z)));
  }

  // The bounds of the occupied bricks in `b` (an empty box when there are none).
  BrickBox tighten(BrickBox b) const {
    if (count(b) == 0) return {};
    for (int a = 0; a < 3; ++a) {
      // Counts of [lo, s) grow with s: the first s where it is non-zero, less one, is the new lo.
      int lo = b.lo[a], hi = b.hi[a];
      while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        BrickBox part = b;
        part.hi[a] = mid;
        (count(part) > 0 ? hi : lo) = mid;
      }
      const int first = lo;
      lo = b.lo[a];
      hi = b.hi[a];
      while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        BrickBox part = b;
        part.lo[a] = mid;
        (count(part) > 0 ? lo : hi) = mid;
      }
      b.lo[a] = first;
      b.hi[a] = lo + 1;
    }
    return b;
  }

 private:
  size_t index(int i, int j, int k) const { return size_t(i) + size_t(n_.x) * (size_t(j) + size_t(n_.y) * size_t(k)); }
  uint32_t& at(int i, int j, int k) { return table_[index(i, j, k)]; }
  uint32_t get(int i, int j, int k) const { return table_[index(i, j, k)]; }

  glm::ivec3 n_;
  std::vector<uint32_t> table_;
};

// Split positions tried per axis: every brick line of a node up to this
// many, else this many evenly spaced (large nodes of coherent occupancy).
constexpr int kMaxCandidateSplits = 32;

class TreeBuilder {
 public:
  TreeBuilder(const BrickGrid& grid, const std::vector<uint8_t>& occupied, const BrickTreeParams& params)
      : counts_(grid, occupied), params_(params) {}

  BrickTree build(const BrickGrid& grid) {
    region(counts_.tighten({{0, 0, 0}, grid.bricks}));
    for (const BrickTree::Node& n : tree_.nodes) tree_.leaves += n.axis < 0;
    return std::move(tree_);
  }

 private:
  // A node for the tight box `b`, split at page lines until it lies in one
  // page; returns its index (-1 when b is empty).
  int32_t region(const BrickBox& b) {
    if (brick_count(b) == 0) return -1;
    const int per_page = params_.page_bricks;
    int axis = -1, pages = 1;
    if (per_page > 0)
      for (int a = 0; a < 3; ++a) {
        const int spanned = (b.hi[a] - 1) / per_page - b.lo[a] / per_page + 1;
        if (spanned > pages) pages = spanned, axis = a;
      }
    if (axis < 0) return subtree(b).first;
    // The page line nearest the middle.
    const int first_line = b.lo[axis] / per_page + 1;
    const int line = (first_line + pages / 2 - 1) * per_page;
    return split_node(b, axis, line, [this](const BrickBox& child) { return std::pair(region(child), 0.0); }).first;
  }

  // The cheapest subtree for the tight box `b`: split where the two sides'
  // boxes cost least, down to fully occupied boxes, then kept as one leaf
  // wherever that costs no more than the leaves below it.
  std::pair<int32_t, double> subtree(const BrickBox& b) {
    const double as_leaf = leaf_cost(b, params_);
    if (counts_.count(b) == brick_count(b)) return {add_leaf(b), as_leaf};
    const auto [axis, line] = best_split(b);
    const size_t first = tree_.nodes.size();
    const auto [index, below_cost] = split_node(b, axis, line, [this](const BrickBox& child) { return subtree(child); });
    if (as_leaf <= below_cost) {
      tree_.nodes.resize(first);
      return {add_leaf(b), as_leaf};
    }
    return {index, below_cost};
  }

  std::pair<int, int> best_split(const BrickBox& b) const {
    int best_axis = -1, best_line = 0;
    double best = INFINITY;
    for (int a = 0; a < 3; ++a) {
      const int extent = b.hi[a] - b.lo[a];
      if (extent < 2) continue;
      const int tries = std::min(extent - 1, kMaxCandidateSplits);
      for (int t = 1; t <= tries; ++t) {
        const int line = b.lo[a] + int(int64_t(t) * extent / (tries + 1));
        BrickBox below = b, above = b;
        below.hi[a] = line;
        above.lo[a] = line;
        const double cost = leaf_cost(counts_.tighten(below), params_) + leaf_cost(counts_.tighten(above), params_);
        // Ties go to the most even split.
        const double balance = std::abs(2 * line - b.lo[a] - b.hi[a]) * 1e-9;
        if (cost + balance < best) best = cost + balance, best_axis = a, best_line = line;
      }
    }
    return {best_axis, best_line};
  }

  // An inner node for `b` split at `line` on `axis`, its children made by
  // `child` from their tight boxes; returns the node and its children's cost.
  template <typename MakeChild>
  std::pair<int32_t, double> split_node(const BrickBox& b, int axis, int line, MakeChild&& child) {
    const auto index = int32_t(tree_.nodes.size());
    tree_.nodes.push_back({b, axis, line});
    BrickBox below = b, above = b;
    below.hi[axis] = line;
    above.lo[axis] = line;
    const auto [lower, lower_cost] = child(counts_.tighten(below));
    const auto [upper, upper_cost] = child(counts_.tighten(above));
    tree_.nodes[size_t(index)].below = lower;
    tree_.nodes[size_t(index)].above = upper;
    return {index, lower_cost + upper_cost};
  }

  int32_t add_leaf(const BrickBox& b) {
    tree_.nodes.push_back({b});
    return int32_t(tree_.nodes.size() - 1);
  }

  OccupancyCounts counts_;
  BrickTreeParams params_;
  BrickTree tree_;
};

}  // namespace

double leaf_cost(const BrickBox& box, const BrickTreeParams& params) {
  if (brick_count(box) == 0) return 0;
  const glm::dvec3 e = glm::dvec3(box.hi - box.lo);
  return params.box_cost + 0.5 * (e.x * e.y + e.y * e.z + e.z * e.x) + params.volume_cost * e.x * e.y * e.z;
}

BrickTree build_brick_tree(const BrickGrid& grid, const std::vector<uint8_t>& occupied, const BrickTreeParams& params) {
  if (occupied.size() != size_t(grid.count())) return {};
  return TreeBuilder(grid, occupied, params).build(grid);
}

std::vector<BrickBox> leaves_front_to_back(const BrickGrid& grid, const BrickTree& tree, const ViewRays& rays) {
  std::vector<BrickBox> leaves;
  if (tree.nodes.empty()) return leaves;
  leaves.reserve(size_t(tree.leaves));
  std::vector<int32_t> stack{0};
  while (!stack.empty()) {
    const BrickTree::Node& n = tree.nodes[size_t(stack.back())];
    stack.pop_back();
    if (n.axis < 0) {
      leaves.push_back(n.box);
      continue;
    }
    // A ray crosses the split plane at most once, from the eye's side (for
    // orthographic rays: the side the direction leaves) to the other; a ray
    // in the plane meets only one side's interiors.
    const bool below_first = rays.perspective ? rays.eye[n.axis] < grid.line(n.axis, n.split)
                                              : rays.direction[n.axis] >= 0;
    const int32_t first = below_first ? n.below : n.above, second = below_first ? n.above : n.below;
    if (second >= 0) stack.push_back(second);
    if (first >= 0) stack.push_back(first);
  }
  return leaves;
}

}  // namespace lamina
