// A Volume over samples a program already holds in memory (a numpy array, its
// own buffer), placed in world space the way the file readers place theirs.
#pragma once

#include <string>

#include "lamina/volume/volume.h"

namespace lamina {

struct ArrayVolumeParams {
  glm::dvec3 spacing{1.0};        // world units between samples along x, y, z
  glm::dvec3 first_sample{0.0};   // world position of sample (0, 0, 0), like a file's origin
  glm::dmat3 direction{1.0};      // columns: world directions of the x, y, z axes
  double rescale_slope = 1.0;     // data value = slope * stored + intercept
  double rescale_intercept = 0.0;
  std::string source = "array";   // names the volume in messages
};

// `voxels` holds dims.x * dims.y * dims.z samples of `type`, native byte
// order, x fastest; a VoxelBuffer::view is kept as a view (no copy). Checks
// what the readers check (dimensions, size limit, spacing, finite values, a
// direction that is not degenerate; a sheared one is orthonormalised with a
// note) and throws a bad-input error naming params.source.
Volume make_array_volume(VoxelBuffer voxels, VoxelType type, const glm::ivec3& dims,
                         const ArrayVolumeParams& params = {});

}  // namespace lamina
