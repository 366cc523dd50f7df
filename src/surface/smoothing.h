// Smoothing a surface mesh without shrinking it: Taubin's lambda|mu
// filter (Taubin 1995, "A signal processing approach to fair surface design").
//
//   smoothing_params params;
//   params.iterations = 10;
//   smooth_mesh(mesh, params);
//
// Each iteration moves every vertex by lambda times its umbrella vector (the
// mean of its neighbours minus itself: a Laplacian step, which shrinks), then
// by mu (< 0) times the new umbrella vector (which inflates back). On a
// mesh's frequencies k (eigenvalues of the umbrella operator, 0 to 2) the
// pair scales by f(k) = (1 - lambda k)(1 - mu k): about 1 below the pass band
// k_pb = 1/lambda + 1/mu, so the shape and its volume stay, and below 1 above
// it, so the staircase of a binary segmentation's surface is damped. The
// triangles (and so the topology) are unchanged; the normals are recomputed
// as the area-weighted mean of the smoothed triangles' normals.
#pragma once

#include "lamina/surface/isosurface.h"

namespace lamina {

struct smoothing_params {
  int iterations = 10;   // lambda|mu pairs
  double lambda = 0.5;   // the shrinking step, in (0, 1)
  double pass_band = 0.1;  // k_pb: mu = 1 / (k_pb - 1 / lambda)
};

// Smooths `mesh`'s positions in place and recomputes its normals. Vertices of
// the mesh's boundary edges (a surface cut by the volume's box) stay where they are.
void smooth_mesh(surface_mesh& mesh, const smoothing_params& params = {});

// Bytes smooth_mesh holds besides the mesh: the vertex rings (two neighbours
// per triangle corner), a second copy of the positions and the normal sums.
uint64_t smoothing_bytes(uint64_t vertices, uint64_t triangles);

// The volume a closed, consistently wound mesh encloses (the divergence
// theorem over its triangles), in world units cubed; positive for
// counter-clockwise triangles seen from outside.
double enclosed_volume(const surface_mesh& mesh);

}  // namespace lamina
