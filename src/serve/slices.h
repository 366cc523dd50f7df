// The three axis-aligned slices through a point of a volume, as 8-bit grey
// images for the page's slice views (GL-free, from the voxels).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "lamina/volume/volume.h"

namespace lamina {

struct SliceImage {
  int axis = 2;        // the axis the slice is perpendicular to: 2 axial (z), 1 coronal (y), 0 sagittal (x)
  int index = 0;       // the voxel plane along it
  int width = 0;       // pixels along the image's horizontal voxel axis
  int height = 0;
  double extent_x = 0; // world size of the image's width and height (for the aspect ratio)
  double extent_y = 0;
  std::vector<uint8_t> pixels;  // rows from the top
};

// The slice perpendicular to `axis` through `point` (in [0, 1] of the
// extent), data values mapped linearly from [lo, hi] to 0..255. Axial: x to
// the right, y down; coronal: x to the right, z up; sagittal: y to the right, z up.
SliceImage extract_slice(const Volume& volume, int axis, const glm::dvec3& point, ValueRange window);

}  // namespace lamina
