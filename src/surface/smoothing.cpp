#include "lamina/surface/smoothing.h"

#include <algorithm>
#include <glm/geometric.hpp>
#include <vector>

#include "lamina/common/parallel.h"

namespace lamina {

namespace {

// Each vertex's neighbours, once per triangle edge at it: a closed manifold
// mesh lists each neighbour twice, so their mean is the umbrella's mean
// without removing the repeats.
struct vertex_rings {
  std::vector<uint64_t> first;      // vertex v's neighbours: [first[v], first[v + 1])
  std::vector<uint32_t> neighbour;
  std::vector<uint8_t> fixed;       // 1: on a boundary edge (a neighbour listed once)
};

vertex_rings rings_of(const surface_mesh& mesh) {
  vertex_rings r;
  const size_t n = mesh.positions.size();
  r.first.assign(n + 1, 0);
  for (const auto& t : mesh.triangles)
    for (uint32_t v : t) r.first[v + 1] += 2;
  for (size_t v = 0; v < n; ++v) r.first[v + 1] += r.first[v];
  r.neighbour.resize(r.first[n]);
  std::vector<uint64_t> next(r.first.begin(), r.first.end() - 1);
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) {
      const uint32_t v = t[c];
      r.neighbour[next[v]++] = t[(c + 1) % 3];
      r.neighbour[next[v]++] = t[(c + 2) % 3];
    }
  r.fixed.assign(n, 0);
  parallel_for(0, int64_t(n), [&](int64_t v) {
    const auto begin = r.neighbour.begin() + int64_t(r.first[size_t(v)]);
    const auto end = r.neighbour.begin() + int64_t(r.first[size_t(v) + 1]);
    std::sort(begin, end);
    for (auto it = begin; it != end;) {
      const auto run = std::find_if(it, end, [&](uint32_t w) { return w != *it; });
      if (run - it == 1) r.fixed[size_t(v)] = 1;
      it = run;
    }
  }, 0, 4096);
  return r;
}

// to[v] = from[v] + factor (mean of v's neighbours - from[v]), boundary vertices kept.
void umbrella_step(const vertex_rings& r, const std::vector<glm::vec3>& from, std::vector<glm::vec3>& to,
                   double factor) {
  parallel_for(0, int64_t(from.size()), [&](int64_t v) {
    const uint64_t begin = r.first[size_t(v)], end = r.first[size_t(v) + 1];
    if (r.fixed[size_t(v)] || begin == end) {
      to[size_t(v)] = from[size_t(v)];
      return;
    }
    glm::dvec3 sum(0.0);
    for (uint64_t e = begin; e < end; ++e) sum += glm::dvec3(from[r.neighbour[e]]);
    const glm::dvec3 p(from[size_t(v)]);
    to[size_t(v)] = glm::vec3(p + factor * (sum / double(end - begin) - p));
  }, 0, 8192);
}

}  // namespace

uint64_t smoothing_bytes(uint64_t vertices, uint64_t triangles) {
  return triangles * 6 * sizeof(uint32_t) + vertices * (sizeof(uint64_t) + 1 + sizeof(glm::vec3) + sizeof(glm::dvec3));
}

void smooth_mesh(surface_mesh& mesh, const smoothing_params& params) {
  if (params.iterations <= 0 || mesh.positions.empty()) return;
  const vertex_rings rings = rings_of(mesh);
  const double mu = 1.0 / (params.pass_band - 1.0 / params.lambda);
  std::vector<glm::vec3> other(mesh.positions.size());
  for (int i = 0; i < params.iterations; ++i) {
    umbrella_step(rings, mesh.positions, other, params.lambda);
    umbrella_step(rings, other, mesh.positions, mu);
  }
  // The smoothed surface's normals: each triangle's area-weighted normal summed at its corners.
  std::vector<glm::dvec3> sum(mesh.positions.size(), glm::dvec3(0.0));
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t[0]]);
    const glm::dvec3 n = glm::cross(glm::dvec3(mesh.positions[t[1]]) - a, glm::dvec3(mesh.positions[t[2]]) - a);
    for (uint32_t v : t) sum[v] += n;
  }
  for (size_t v = 0; v < sum.size(); ++v)
    if (glm::length(sum[v]) > 0) mesh.normals[v] = glm::vec3(glm::normalize(sum[v]));
}

double enclosed_volume(const surface_mesh& mesh) {
  // Each triangle (a, b, c) adds the signed volume of the tetrahedron it
  // makes with the origin, a . (b x c) / 6.
  double volume = 0;
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t[0]]), b(mesh.positions[t[1]]), c(mesh.positions[t[2]]);
    volume += glm::dot(a, glm::cross(b, c));
  }
  return volume / 6;
}

}  // namespace lamina
