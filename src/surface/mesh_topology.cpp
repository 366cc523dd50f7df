#include "lamina/surface/mesh_topology.h"

#include <algorithm>
#include <glm/geometric.hpp>
#include <numeric>

namespace lamina {

mesh_topology measure_topology(const std::vector<glm::vec3>& positions,
                               const std::vector<std::array<uint32_t, 3>>& triangles) {
  mesh_topology topology;
  topology.triangles = int64_t(triangles.size());
  // Edges as (low, high, direction) keys, sorted so equal edges are adjacent.
  struct directed_edge {
    uint64_t key;
    bool forward;
    bool operator<(const directed_edge& o) const { return key < o.key || (key == o.key && forward < o.forward); }
  };
  std::vector<directed_edge> edges;
  edges.reserve(triangles.size() * 3);
  std::vector<uint32_t> parent(positions.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  std::vector<bool> used(positions.size(), false);
  for (const auto& t : triangles) {
    const glm::dvec3 a(positions[t[0]]), b(positions[t[1]]), c(positions[t[2]]);
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || glm::length(glm::cross(b - a, c - a)) == 0)
      ++topology.degenerate_triangles;
    for (int s = 0; s < 3; ++s) {
      const uint32_t p = t[s], q = t[(s + 1) % 3];
      used[p] = true;
      edges.push_back({uint64_t(std::min(p, q)) << 32 | std::max(p, q), p < q});
      parent[find(p)] = find(q);
    }
  }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i, forward = 0;
    while (j < edges.size() && edges[j].key == edges[i].key) forward += edges[j++].forward;
    const size_t count = j - i;
    ++topology.edges;
    if (count == 1) ++topology.boundary_edges;
    if (count >= 3) ++topology.nonmanifold_edges;
    if (count == 2 && forward != 1) ++topology.misoriented_edges;
    i = j;
  }
  for (uint32_t v = 0; v < positions.size(); ++v)
    if (used[v]) {
      ++topology.vertices;
      topology.components += find(v) == v;
    }
  return topology;
}

}  // namespace lamina
