// One frame of a slicing mode, planned without GL: the camera in the
// volume's frame, the lattice planes to draw and the projection.
//
// Planes are perpendicular to `normal` (the view direction for slice3d, an
// axis for slice2d) on the world-anchored lattice of geometry/slicing.h. With
// perspective, planes closer to the eye than near_distance are dropped; the
// planes being parallel to the image plane, a plane is either wholly drawn or
// wholly dropped, so no polygon needs clipping, and the first plane drawn
// integrates from the eye (shaders/slice3d.frag.glsl), so a camera inside the
// volume sees everything in front of it.
#pragma once

#include <glm/mat4x4.hpp>

#include "lamina/geometry/camera.h"
#include "lamina/geometry/slicing.h"
#include "lamina/volume/volume.h"

namespace lamina {

struct SliceFrame {
  Camera camera;                  // in the volume's frame
  Box box;                        // the volume's box in its frame: [0, extent]
  SliceLattice lattice;           // the planes drawn: [first, last]
  double near_distance = 0;       // GL clip distances along the view from the eye
  double far_distance = 1;
  glm::dmat4 view_projection{1.0};
};

// Planes nearer to a perspective eye than this fraction of the sample distance are dropped.
inline constexpr double kNearPlaneFraction = 1e-2;

SliceFrame plan_slice_frame(const Volume& volume, const Camera& world_camera, const glm::dvec3& normal_in_volume,
                            double sample_distance);

}  // namespace lamina
