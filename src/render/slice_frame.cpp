#include "lamina/render/slice_frame.h"

#include <algorithm>
#include <cmath>

namespace lamina {

SliceFrame plan_slice_frame(const Volume& volume, const Camera& world_camera, const glm::dvec3& normal_in_volume,
                            double sample_distance) {
  SliceFrame frame;
  frame.camera = camera_in_volume_frame(world_camera, volume);
  frame.box = volume.local_box();
  frame.lattice = make_slice_lattice(frame.box, normal_in_volume, sample_distance);
  const Camera& c = frame.camera;

  // Distances of the box's corners along the view from the eye.
  double nearest = INFINITY, farthest = -INFINITY;
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 corner((i & 1) ? frame.box.max.x : 0.0, (i & 2) ? frame.box.max.y : 0.0,
                            (i & 4) ? frame.box.max.z : 0.0);
    const double distance = glm::dot(c.forward, corner - c.eye);
    nearest = std::min(nearest, distance);
    farthest = std::max(farthest, distance);
  }
  const double margin = sample_distance + 1e-3 * (farthest - nearest);
  if (c.perspective) {
    const double drop = kNearPlaneFraction * sample_distance;
    // Along the plane normal the eye sits at dot(n, eye); planes at k d closer than `drop` go.
    const double eye_offset = glm::dot(normal_in_volume, c.eye);
    const double cos_axis = glm::dot(normal_in_volume, c.forward);
    if (cos_axis > 0) {
      const int64_t first_visible = int64_t(std::floor((eye_offset + drop * cos_axis) / sample_distance)) + 1;
      frame.lattice.first = std::max(frame.lattice.first, first_visible);
      if (frame.lattice.last < frame.lattice.first) frame.lattice.last = frame.lattice.first - 1;
    }
    frame.near_distance = 0.5 * drop;
    frame.far_distance = std::max(farthest + margin, frame.near_distance * 2);
  } else {
    frame.near_distance = nearest - margin;
    frame.far_distance = farthest + margin;
  }
  frame.view_projection = projection_matrix(c, frame.near_distance, frame.far_distance) * view_matrix(c);
  return frame;
}

}  // namespace lamina
