// Extraction in flying-edges-style passes over slabs of z layers (threads
// take whole slabs; every array is sized before it is written, so the bytes
// do not depend on the threads):
//   1. count: per sample row, the cut x-, y- and z-edges that start on it;
//      per cell row, the triangles and extra vertices of its cells;
//   2. prefix sums give each row its first vertex and first triangle;
//   3. write: each row writes its vertices and each cell row its triangles,
//      naming an edge's vertex by its row's first vertex plus its rank in the row.
// The parts: surface/row_sides.h classifies rows and finds their cut edges
// and cells; surface/edge_vertices.h places vertices and their normals;
// surface/isosurface_pass.h runs one isovalue's passes; this file sizes the
// mesh, runs every isovalue's passes into it and takes face normals.
#include "lamina/surface/isosurface.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <string>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/surface/isosurface_pass.h"

namespace lamina {

namespace {

using isosurface_detail::isosurface_pass;
using isosurface_detail::placement;
using isosurface_detail::surface_counts;

void face_weighted_normals(surface_mesh& mesh) {
  std::vector<glm::dvec3> sum(mesh.positions.size(), glm::dvec3(0.0));
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t[0]]), b(mesh.positions[t[1]]), c(mesh.positions[t[2]]);
    const glm::dvec3 area_normal = glm::cross(b - a, c - a);
    for (uint32_t v : t) sum[v] += area_normal;
  }
  for (size_t v = 0; v < sum.size(); ++v) {
    const double length = glm::length(sum[v]);
    if (length > 0) mesh.normals[v] = glm::vec3(sum[v] / length);
  }
}

template <typename T>
surface_mesh extract_typed(const Volume& volume, const isosurface_params& params) {
  surface_mesh mesh;
  const glm::ivec3 n = volume.dims;
  if (n.x < 2 || n.y < 2 || n.z < 2 || params.isovalues.empty()) {
    mesh.surface_first_triangle.assign(params.isovalues.size() + 1, 0);
    return mesh;
  }
  placement place;
  place.direction = volume.direction;
  place.to_world = volume.direction * glm::dmat3(glm::dvec3(volume.spacing.x, 0, 0), glm::dvec3(0, volume.spacing.y, 0),
                                                 glm::dvec3(0, 0, volume.spacing.z));
  place.centre_of_first = volume.origin + place.to_world * glm::dvec3(0.5);
  place.gradient_scale = volume.rescale_slope / (2.0 * volume.spacing);
  place.gradient_floor = 1e-6 * data_range(volume).width();
  // Count every isovalue, size the arrays once, then write.
  std::vector<surface_counts> counts(params.isovalues.size());
  std::vector<isosurface_pass<T>> passes;
  passes.reserve(params.isovalues.size());
  uint64_t vertices = 0, triangles = 0;
  for (size_t s = 0; s < params.isovalues.size(); ++s) {
    passes.emplace_back(volume, params.isovalues[s], place, params);
    passes[s].count(counts[s], params.threads);
    vertices += counts[s].vertex_count;
    triangles += counts[s].triangle_count;
  }
  if (vertices > std::numeric_limits<uint32_t>::max())
    throw_bad_input(volume.source, "the isosurface has " + std::to_string(vertices) +
                                       " vertices, more than 32-bit indices address");
  if (params.before_allocation) params.before_allocation(vertices, triangles);
  // Ordinary pages: see docs/performance.md on transparent huge pages for the mesh.
  mesh.positions.resize(vertices);
  mesh.normals.resize(vertices);
  mesh.triangles.resize(triangles);
  mesh.surface_first_triangle.assign(1, 0);
  uint64_t vertex_base = 0, triangle_base = 0;
  for (size_t s = 0; s < params.isovalues.size(); ++s) {
    passes[s].write(counts[s], mesh, vertex_base, triangle_base, params.threads);
    vertex_base += counts[s].vertex_count;
    triangle_base += counts[s].triangle_count;
    mesh.surface_first_triangle.push_back(uint32_t(triangle_base));
  }
  if (params.normals == surface_normals::faces) face_weighted_normals(mesh);
  return mesh;
}

}  // namespace

surface_mesh extract_isosurface(const Volume& volume, const isosurface_params& params) {
  for (double iso : params.isovalues)
    if (!std::isfinite(iso)) throw_bad_input(volume.source, "the isovalue " + std::to_string(iso) + " is not finite");
  switch (volume.type) {
    case VoxelType::u8: return extract_typed<uint8_t>(volume, params);
    case VoxelType::i8: return extract_typed<int8_t>(volume, params);
    case VoxelType::u16: return extract_typed<uint16_t>(volume, params);
    case VoxelType::i16: return extract_typed<int16_t>(volume, params);
    case VoxelType::u32: return extract_typed<uint32_t>(volume, params);
    case VoxelType::i32: return extract_typed<int32_t>(volume, params);
    case VoxelType::f32: return extract_typed<float>(volume, params);
  }
  return {};
}

}  // namespace lamina
