// The camera of docs/spec.md section 4: it orbits the box centre.
//
// Azimuth 0, elevation 0: the eye is on the +Z side looking toward -Z, image
// right = +X, image up = +Y. Azimuth turns the eye about +Y through the
// centre, then elevation about the camera's right axis (VTK's Azimuth() then
// Elevation()); up is re-orthogonalised (right x forward).
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "lamina/geometry/box.h"

namespace lamina {

struct CameraParams {
  double azimuth = 0;     // degrees
  double elevation = 0;   // degrees
  double zoom = 1;        // > 0; orthographic: half-height R / zoom; perspective: eye at R / sin(15 deg) / zoom
  bool perspective = false;
  int width = 512;
  int height = 512;
};

struct Camera {
  glm::dvec3 center{0.0};        // the point looked at (box centre)
  glm::dvec3 eye{0.0, 0.0, 1.0};  // perspective: the centre of projection; orthographic: a point behind the box
  glm::dvec3 forward{0.0, 0.0, -1.0};  // unit, eye -> centre
  glm::dvec3 right{1.0, 0.0, 0.0};     // unit, image +x
  glm::dvec3 up{0.0, 1.0, 0.0};        // unit, image +y
  bool perspective = false;
  double half_height = 1;        // orthographic: world units; perspective: tan(fov_y / 2)
  int width = 512;
  int height = 512;

  double aspect() const { return double(width) / double(height); }
};

inline constexpr double kPerspectiveFovYDegrees = 30.0;

// The camera looking at `center`, sized by the bounding-sphere `radius`, per SPEC 4.
Camera make_camera(const glm::dvec3& center, double radius, const CameraParams& params);
// The camera looking at `box` (in the frame the box is given in).
inline Camera make_camera(const Box& box, const CameraParams& params) {
  return make_camera(box.center(), box.radius(), params);
}

// The ray through pixel coordinates (px, py): x to the right, y down from the
// top edge, in pixels; pixel (i, j) has its centre at (i + 0.5, j + 0.5).
// Orthographic rays start on a plane behind the box (at `eye`), perspective rays at the eye.
Ray camera_ray(const Camera& camera, double px, double py);

// The same camera expressed in another frame: p_new = rotation * (p - translation).
// Used to move the world camera into a volume's own frame (direction matrix D:
// rotation = transpose(D), translation = origin).
Camera transform_camera(const Camera& camera, const glm::dmat3& rotation, const glm::dvec3& translation);

// GL matrices (column-major, right-handed, camera looking down -z).
glm::dmat4 view_matrix(const Camera& camera);
// near and far are distances along `forward` from `eye`.
glm::dmat4 projection_matrix(const Camera& camera, double near_distance, double far_distance);

}  // namespace lamina
