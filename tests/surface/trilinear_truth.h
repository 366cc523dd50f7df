// Ground truth for isosurface tests: the topology of the trilinear
// interpolant's isosurface over a grid, found by resampling every cell finely
// (independent of src/surface/).
//   P = {f >= 0} on the fine points (samples equal to 0 count as raised by an infinitesimal),
//   components of the surface = components(P) + components(complement) - 1
//     (the box is a ball: pieces and surfaces form a tree),
//   chi(surface) = 2 chi(P) - chi(P on the box's boundary)
//     (chi of a 3-manifold's boundary is twice its own; the boundary is the surface
//      glued to P's part of the box's faces along circles).
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

#include "lamina/volume/volume.h"

namespace lamina::test {

struct trilinear_topology {
  int64_t components = 0;
  int64_t euler_characteristic = 0;
  bool operator==(const trilinear_topology&) const = default;
};

// An f32 Volume of `values` (x fastest), unit spacing.
Volume float_grid(const std::vector<double>& values, glm::ivec3 n);

// `values` on an n.x * n.y * n.z grid (x fastest), isovalue 0, `r` fine steps per cell.
trilinear_topology resampled_topology(const std::vector<double>& values, glm::ivec3 n, int r);

// Whether one cell's corner values (corner c = x | y << 1 | z << 2) put a
// face's or a z slice's bilinear saddle so close to the isovalue 0 that the
// channel it opens is narrower than `margin` (as |saddle| / |curvature|): the
// resampling cannot resolve such cells.
bool near_tie(const double v[8], double margin);

}  // namespace lamina::test
