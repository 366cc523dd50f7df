// Isosurfaces of a Volume: the surface where the trilinear interpolant of the
// samples equals an isovalue, as an indexed triangle mesh in world space.
//
//   isosurface_params params;
//   params.isovalues = {500};
//   surface_mesh mesh = extract_isosurface(volume, params);
//
// The mesh has the topology of the trilinear interpolant (surface/cell_topology.h:
// the asymptotic decider on faces, the interior joins inside cells, as Marching
// Cubes 33 resolves them). The equal-value rule: a sample whose data value is
// >= the isovalue is inside; a surface vertex is kept at least kEdgeMargin of
// its edge away from both samples, so that no two vertices coincide and no
// triangle has zero area, while the topology is that of the field with its
// equal samples raised by an infinitesimal. Normals point from inside
// (higher values) to outside. The bytes of the mesh do not depend on the
// number of threads.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <glm/vec3.hpp>
#include <vector>

#include "lamina/volume/volume.h"

namespace lamina {

// The least fraction of an edge between a surface vertex and a sample.
inline constexpr double kEdgeMargin = 1.0 / 1024;

enum class surface_normals {
  gradient,  // the central-difference gradient (SPEC 3) interpolated along the cut edge
  faces,     // the area-weighted mean of the vertex's triangles' normals
};

struct isosurface_params {
  std::vector<double> isovalues;  // data values (after the file's rescale)
  surface_normals normals = surface_normals::gradient;
  int threads = 0;  // 0: every core
  // Out of core (surface/paged_isosurface.h): with prepare_layers set, every
  // pass visits the cells a stage of about `stage_layers` z layers at a time
  // and first calls prepare_layers(first, end); until its next call the pass
  // reads only the sample layers [first, end) (the stage's cells, its edges'
  // gradients: one layer on either side).
  std::function<void(int64_t first, int64_t end)> prepare_layers;
  int64_t stage_layers = 0;
  // Called once the passes have counted the mesh, before its arrays are
  // allocated: a budget check may throw there.
  std::function<void(uint64_t vertices, uint64_t triangles)> before_allocation;
};

struct surface_mesh {
  std::vector<glm::vec3> positions;  // world coordinates
  std::vector<glm::vec3> normals;    // unit, one per position
  std::vector<std::array<uint32_t, 3>> triangles;
  // Isovalue s's triangles are [surface_first_triangle[s], surface_first_triangle[s + 1]).
  std::vector<uint32_t> surface_first_triangle{0};
};

// Throws a bad-input error naming volume.source when an isovalue is not finite
// or the mesh would need more than 2^32 vertices.
surface_mesh extract_isosurface(const Volume& volume, const isosurface_params& params);

}  // namespace lamina
