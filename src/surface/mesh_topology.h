// What a triangle mesh is, topologically: the checks every isosurface test
// and `lamina mesh --json` report.
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

namespace lamina {

struct mesh_topology {
  int64_t vertices = 0;           // vertices used by a triangle
  int64_t edges = 0;              // distinct undirected edges
  int64_t triangles = 0;
  int64_t components = 0;         // connected through shared vertices
  int64_t boundary_edges = 0;     // edges of one triangle
  int64_t nonmanifold_edges = 0;  // edges of three or more triangles
  int64_t misoriented_edges = 0;  // edges two triangles traverse the same way
  int64_t degenerate_triangles = 0;  // repeated vertex or zero area
  int64_t euler_characteristic() const { return vertices - edges + triangles; }
};

mesh_topology measure_topology(const std::vector<glm::vec3>& positions,
                               const std::vector<std::array<uint32_t, 3>>& triangles);

}  // namespace lamina
