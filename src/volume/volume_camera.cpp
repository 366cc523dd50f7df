// The volume's cameras, apart from volume.cpp: they need lamina_geometry,
// which a program using only the readers does not have to link.
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "lamina/volume/volume.h"

namespace lamina {

Camera make_volume_camera(const Volume& volume, const CameraParams& params) {
  const glm::dvec3 e = volume.extent();
  return make_camera(volume_to_world(volume, 0.5 * e), 0.5 * glm::length(e), params);
}

Camera camera_in_volume_frame(const Camera& world_camera, const Volume& volume) {
  return transform_camera(world_camera, glm::transpose(volume.direction), volume.origin);
}

}  // namespace lamina
