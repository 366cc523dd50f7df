// The volume seen through one isovalue, where it sits in the world, and the
// surface's vertices on cut edges: positions interpolated along the edge,
// normals from the data's central-difference gradient (SPEC 3) at the edge's
// two samples, interpolated the same way. Internal to surface/isosurface.cpp.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

namespace lamina::isosurface_detail {

// A sample equal to the isovalue is inside, as if raised by an infinitesimal:
// its shifted value becomes this tiny positive number, so every decider sees
// the perturbed field.
constexpr double kRaisedZero = 1e-200;

template <typename T>
T load(const uint8_t* data, size_t index) {
  T value;
  std::memcpy(&value, data + index * sizeof(T), sizeof(T));
  return value;
}

// The volume seen through one isovalue: f = sign * (stored - stored isovalue),
// >= 0 inside, with sign = sign(rescale slope) so that inside means data >= isovalue.
template <typename T>
struct shifted_field {
  const uint8_t* data = nullptr;
  glm::ivec3 dims{0};
  double iso_stored = 0;
  double sign = 1;

  double at(size_t index) const {
    const double f = sign * (double(load<T>(data, index)) - iso_stored);
    return f == 0 ? kRaisedZero : f;
  }
  double stored(size_t index) const { return double(load<T>(data, index)); }
};

// Where the volume sits in the world, and how its gradient is taken.
struct placement {
  glm::dvec3 centre_of_first{0.0};  // world position of sample (0, 0, 0): origin + direction (spacing / 2)
  glm::dmat3 to_world{1.0};         // direction * diag(spacing): sample steps to world
  glm::dvec3 gradient_scale{0.5};   // slope / (2 spacing): central differences to data units per length
  glm::dmat3 direction{1.0};
  double gradient_floor = 0;
};

// m v, written out so that it inlines in the per-vertex code.
[[gnu::always_inline]] inline glm::dvec3 apply(const glm::dmat3& m, const glm::dvec3& v) {
  return {m[0][0] * v.x + m[1][0] * v.y + m[2][0] * v.z, m[0][1] * v.x + m[1][1] * v.y + m[2][1] * v.z,
          m[0][2] * v.x + m[1][2] * v.y + m[2][2] * v.z};
}

struct surface_vertex {
  glm::dvec3 position;
  glm::dvec3 normal;
};

// The central differences of the stored values at sample `at` = (i, j, k)
// (SPEC 3: neighbours clamped at the volume's faces; the divisor 2 h and the
// slope are applied by the caller).
template <typename T>
[[gnu::always_inline]] inline glm::dvec3 stored_differences(const shifted_field<T>& f, size_t at, glm::i64vec3 p) {
  const size_t sy = size_t(f.dims.x), sz = size_t(f.dims.x) * size_t(f.dims.y);
  const size_t dx0 = p.x > 0 ? 1 : 0, dx1 = p.x + 1 < f.dims.x ? 1 : 0;
  const size_t dy0 = p.y > 0 ? sy : 0, dy1 = p.y + 1 < f.dims.y ? sy : 0;
  const size_t dz0 = p.z > 0 ? sz : 0, dz1 = p.z + 1 < f.dims.z ? sz : 0;
  return {f.stored(at + dx1) - f.stored(at - dx0), f.stored(at + dy1) - f.stored(at - dy0),
          f.stored(at + dz1) - f.stored(at - dz0)};
}

// The vertex on the edge from sample p (index `at`) to its neighbour along
// Axis, with shifted values f0 at p and f1 at the neighbour (opposite sides).
// The normal is the data-value gradient interpolated along the edge.
template <int Axis, typename T>
[[gnu::always_inline]] inline surface_vertex edge_vertex(const shifted_field<T>& f, const placement& place,
                                                         glm::i64vec3 p, size_t at, double f0, double f1) {
  const double t = std::clamp(f0 / (f0 - f1), kEdgeMargin, 1 - kEdgeMargin);
  glm::dvec3 local(p);
  local[Axis] += t;
  surface_vertex v;
  v.position = place.centre_of_first + apply(place.to_world, local);
  glm::i64vec3 q = p;
  q[Axis] += 1;
  const size_t step = Axis == 0 ? 1 : Axis == 1 ? size_t(f.dims.x) : size_t(f.dims.x) * size_t(f.dims.y);
  const glm::dvec3 g =
      place.gradient_scale * ((1 - t) * stored_differences(f, at, p) + t * stored_differences(f, at + step, q));
  const double length = glm::length(g);
  if (length > place.gradient_floor) {
    v.normal = apply(place.direction, -g / length);
  } else {
    // No gradient: the normal leaves the inside sample along the edge.
    glm::dvec3 along(0.0);
    along[Axis] = f0 >= 0 ? 1 : -1;
    v.normal = apply(place.direction, along);
  }
  return v;
}

template <typename T>
surface_vertex edge_vertex(const shifted_field<T>& f, const placement& place, glm::i64vec3 p, int axis, double f0,
                           double f1) {
  const size_t at = size_t(p.x) + size_t(f.dims.x) * (size_t(p.y) + size_t(f.dims.y) * size_t(p.z));
  if (axis == 0) return edge_vertex<0>(f, place, p, at, f0, f1);
  if (axis == 1) return edge_vertex<1>(f, place, p, at, f0, f1);
  return edge_vertex<2>(f, place, p, at, f0, f1);
}

}  // namespace lamina::isosurface_detail
