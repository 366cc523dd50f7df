// slice3d's slabs (geometry/slabs.h): the lattice's planes cut into runs of
// planes_per_slab planes, one polygon per slab and box, as the vertices of
// one buffer; and the screen-space measures a frame needs of its boxes.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "lamina/common/parallel.h"
#include "lamina/geometry/box.h"
#include "lamina/geometry/slabs.h"
#include "lamina/geometry/slicing.h"
#include "lamina/gl/resources.h"
#include "lamina/render/slice_frame.h"

namespace lamina {

// One vertex of a slab polygon: its position, and the box and planes the
// fragment shader samples (shaders/slice3d.vert.glsl).
struct SlabVertex {
  glm::vec3 position;  // on the slab's first plane, volume frame
  glm::vec4 box_lo;    // the box's lower corner, the slab's first plane
  glm::vec4 box_hi;    // the box's upper corner, the slab's last plane
  glm::vec3 texel_offset;  // voxel to texel coordinate in the texture holding the box
};
static_assert(sizeof(SlabVertex) == 14 * sizeof(float), "the vertex array reads 3 + 4 + 4 + 3 packed floats");

// The slab polygons of one frame as triangles, slab by slab in drawing order.
struct SlabGeometry {
  std::vector<SlabVertex> vertices;
  std::vector<GLint> slab_start;     // first vertex of each slab of planes drawn, and the end
  std::vector<int64_t> slab_planes;  // planes in each of them
  std::vector<int64_t> slab_planes_drawn;  // of those, the run some box is drawn on (FrameStats::slices)
  std::vector<int64_t> slab_index;   // which slab of the lattice each is
  int64_t polygons = 0;
  int64_t polygon_vertices = 0;
  int64_t slabs() const { return int64_t(slab_start.size()) - 1; }
};

// How the slabs of a frame are cut and covered.
struct SlabLayout {
  int64_t planes_per_slab = 64;
  ViewRays rays;
  double pixel_size = 1;       // world units per pixel on the image plane (ortho) or at distance 1 (perspective)
  double outer_margin = 0;     // how far the boxes' faces on the volume's faces are moved out
};

// The slab [first, last] planes of the lattice, in drawing order.
inline std::pair<int64_t, int64_t> slab_planes(const SliceLattice& lattice, int64_t per_slab, int64_t i, int64_t slabs,
                                        bool front_to_back) {
  const int64_t s = front_to_back ? i : slabs - 1 - i;
  const int64_t first = lattice.first + s * per_slab;
  return {first, std::min(first + per_slab - 1, lattice.last)};
}

// Covers the planes [first, last] inside `box` with a margin of an eighth of
// a pixel at the slab's far plane (rasterisation is then conservative
// whatever the rounding of the polygon's vertices).
inline std::vector<glm::dvec3> cover_polygon(const Box& box, const SliceLattice& lattice, int64_t first, int64_t last,
                                      const SlabLayout& layout) {
  const double depth = layout.rays.perspective ? lattice.offset(last) - glm::dot(lattice.normal, layout.rays.eye) : 1.0;
  const double margin = std::max(layout.pixel_size * depth / 8.0, 2.0 * layout.outer_margin);
  return slab_cover_polygon(box, lattice, first, last, layout.rays, margin);
}

// Cuts the lattice into slabs and each slab into one polygon per box, boxes
// in the given (front-to-back) order, reversed when drawing back to front.
template <class Boxes>
SlabGeometry build_slabs(const Box& volume_box, const Boxes& boxes, const SliceLattice& lattice,
                         const SlabLayout& layout, bool front_to_back) {
  std::vector<std::pair<int64_t, int64_t>> ranges(boxes.size());
  for (size_t b = 0; b < boxes.size(); ++b) {
    double lo = 0, hi = 0;
    box_range_along(boxes[b].box, lattice.normal, lo, hi);
    ranges[b] = {int64_t(std::floor(lo / lattice.spacing)) - 1, int64_t(std::ceil(hi / lattice.spacing)) + 1};
  }
  const int64_t per_slab = std::max<int64_t>(layout.planes_per_slab, 1);
  const int64_t slabs = (lattice.count() + per_slab - 1) / per_slab;
  std::vector<std::vector<SlabVertex>> slab_vertices(size_t(std::max<int64_t>(slabs, 0)));
  std::vector<int64_t> polygons(slab_vertices.size(), 0), corners(slab_vertices.size(), 0);
  // The planes some box of the slab is drawn on: [drawn_lo, drawn_hi].
  std::vector<int64_t> drawn_lo(slab_vertices.size(), INT64_MAX), drawn_hi(slab_vertices.size(), INT64_MIN);
  parallel_for(0, slabs, [&](int64_t i) {
    const auto [first, last] = slab_planes(lattice, per_slab, i, slabs, front_to_back);
    for (size_t n = 0; n < boxes.size(); ++n) {
      const size_t b = front_to_back ? n : boxes.size() - 1 - n;
      const int64_t lo = std::max(first, ranges[b].first), hi = std::min(last, ranges[b].second);
      if (lo > hi) continue;
      const std::vector<glm::dvec3> polygon = cover_polygon(boxes[b].box, lattice, lo, hi, layout);
      if (polygon.empty()) continue;
      // A box face on the volume's face moves out, so samples on the volume's faces are inside some box.
      glm::dvec3 box_lo = boxes[b].box.min, box_hi = boxes[b].box.max;
      for (int a = 0; a < 3; ++a) {
        if (box_lo[a] <= volume_box.min[a]) box_lo[a] = volume_box.min[a] - layout.outer_margin;
        if (box_hi[a] >= volume_box.max[a]) box_hi[a] = volume_box.max[a] + layout.outer_margin;
      }
      // Plane indices are exact in a float up to 2^24, far beyond kMaxSlicesAcrossDiagonal.
      const glm::vec4 vlo{glm::vec3(box_lo), float(lo)}, vhi{glm::vec3(box_hi), float(hi)};
      std::vector<SlabVertex>& out = slab_vertices[size_t(i)];
      for (size_t v = 1; v + 1 < polygon.size(); ++v)
        for (const glm::dvec3& p : {polygon[0], polygon[v], polygon[v + 1]})
          out.push_back({glm::vec3(p), vlo, vhi, boxes[b].texel_offset});
      ++polygons[size_t(i)];
      corners[size_t(i)] += int64_t(polygon.size());
      drawn_lo[size_t(i)] = std::min(drawn_lo[size_t(i)], lo);
      drawn_hi[size_t(i)] = std::max(drawn_hi[size_t(i)], hi);
    }
  }, 0, 1);
  SlabGeometry geometry;
  size_t total = 0;
  for (const auto& v : slab_vertices) total += v.size();
  geometry.vertices.reserve(total);
  for (int64_t i = 0; i < slabs; ++i) {
    const std::vector<SlabVertex>& v = slab_vertices[size_t(i)];
    if (v.empty()) continue;
    geometry.slab_start.push_back(GLint(geometry.vertices.size()));
    const auto [first, last] = slab_planes(lattice, per_slab, i, slabs, front_to_back);
    geometry.slab_planes.push_back(last - first + 1);
    geometry.slab_planes_drawn.push_back(drawn_hi[size_t(i)] - drawn_lo[size_t(i)] + 1);
    geometry.slab_index.push_back(front_to_back ? i : slabs - 1 - i);
    geometry.vertices.insert(geometry.vertices.end(), v.begin(), v.end());
    geometry.polygons += polygons[size_t(i)];
    geometry.polygon_vertices += corners[size_t(i)];
  }
  geometry.slab_start.push_back(GLint(geometry.vertices.size()));
  return geometry;
}

// Whether any point of `box` can be inside the view frustum: false when all
// eight corners lie outside one clip plane (-w <= x, y, z <= w).
bool in_frustum(const glm::dmat4& view_projection, const Box& box);

// The samples a frame without skipping or termination takes: the whole
// box's cross-section with every plane, in pixels inside the viewport
// (exact but for the pixels on the polygons' edges).
double unskipped_samples(const SliceFrame& frame, int width, int height);

}  // namespace lamina
