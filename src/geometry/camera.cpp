#include "lamina/geometry/camera.h"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace lamina {

namespace {
glm::dvec3 rotate_about(const glm::dvec3& v, const glm::dvec3& axis, double degrees) {
  // Rodrigues' formula; counter-clockwise when seen from the tip of `axis`.
  const double a = glm::radians(degrees);
  return v * std::cos(a) + glm::cross(axis, v) * std::sin(a) + axis * glm::dot(axis, v) * (1.0 - std::cos(a));
}
}  // namespace

Camera make_camera(const glm::dvec3& center, double radius_in, const CameraParams& params) {
  Camera c;
  c.center = center;
  c.perspective = params.perspective;
  c.width = params.width;
  c.height = params.height;
  const double radius = radius_in > 0 ? radius_in : 1.0;

  // Start on +Z, then Azimuth about +Y, then Elevation about the camera's right axis.
  glm::dvec3 to_eye(0.0, 0.0, 1.0);
  glm::dvec3 right(1.0, 0.0, 0.0);
  const glm::dvec3 world_up(0.0, 1.0, 0.0);
  to_eye = rotate_about(to_eye, world_up, params.azimuth);
  right = rotate_about(right, world_up, params.azimuth);
  // VTK's Elevation() turns about -right, so a positive elevation raises the eye (looks down).
  to_eye = rotate_about(to_eye, -right, params.elevation);
  c.forward = glm::normalize(-to_eye);
  c.right = glm::normalize(right);
  // Re-orthogonalised up (SPEC 4): perpendicular to both, so elevation 90
  // looks straight down with image right still the rotated right axis.
  c.up = glm::normalize(glm::cross(c.right, c.forward));

  if (c.perspective) {
    const double distance = radius / std::sin(glm::radians(kPerspectiveFovYDegrees / 2)) / params.zoom;
    c.eye = c.center - distance * c.forward;
    c.half_height = std::tan(glm::radians(kPerspectiveFovYDegrees / 2));
  } else {
    // Any plane fully behind the box works as the ray origin for parallel rays.
    c.eye = c.center - 2.0 * radius * c.forward;
    c.half_height = radius / params.zoom;
  }
  return c;
}

Ray camera_ray(const Camera& camera, double px, double py) {
  // Image-plane coordinates in [-1, 1] on the vertical axis, aspect-scaled horizontally.
  const double u = (2.0 * px / camera.width - 1.0) * camera.half_height * camera.aspect();
  const double v = (1.0 - 2.0 * py / camera.height) * camera.half_height;
  Ray ray;
  if (camera.perspective) {
    ray.origin = camera.eye;
    ray.direction = glm::normalize(camera.forward + u * camera.right + v * camera.up);
  } else {
    ray.origin = camera.eye + u * camera.right + v * camera.up;
    ray.direction = camera.forward;
  }
  return ray;
}

Camera transform_camera(const Camera& camera, const glm::dmat3& rotation, const glm::dvec3& translation) {
  Camera c = camera;
  c.center = rotation * (camera.center - translation);
  c.eye = rotation * (camera.eye - translation);
  c.forward = rotation * camera.forward;
  c.right = rotation * camera.right;
  c.up = rotation * camera.up;
  return c;
}

glm::dmat4 view_matrix(const Camera& camera) {
  // Built from the camera's own axes rather than lookAt(), so a camera moved
  // into a mirrored volume frame (det D = -1) maps pixels exactly as camera_ray() does.
  glm::dmat4 m(1.0);
  for (int i = 0; i < 3; ++i) {
    m[i][0] = camera.right[i];
    m[i][1] = camera.up[i];
    m[i][2] = -camera.forward[i];
  }
  m[3][0] = -glm::dot(camera.right, camera.eye);
  m[3][1] = -glm::dot(camera.up, camera.eye);
  m[3][2] = glm::dot(camera.forward, camera.eye);
  return m;
}

glm::dmat4 projection_matrix(const Camera& camera, double near_distance, double far_distance) {
  if (camera.perspective)
    return glm::perspective(2.0 * std::atan(camera.half_height), camera.aspect(), near_distance, far_distance);
  const double h = camera.half_height, w = h * camera.aspect();
  return glm::ortho(-w, w, -h, h, near_distance, far_distance);
}

}  // namespace lamina
