#include "lamina/volume/array_volume.h"

#include <cmath>
#include <glm/geometric.hpp>

#include "lamina/common/error.h"
#include "lamina/volume/reader_support.h"

namespace lamina {

Volume make_array_volume(VoxelBuffer voxels, VoxelType type, const glm::ivec3& dims,
                         const ArrayVolumeParams& params) {
  check_geometry(params.source, glm::i64vec3(dims), params.spacing, type);
  const size_t need = size_t(dims.x) * size_t(dims.y) * size_t(dims.z) * voxel_size(type);
  if (voxels.size() != need)
    throw_bad_input(params.source, "holds " + std::to_string(voxels.size()) + " bytes, " +
                                       std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" +
                                       std::to_string(dims.z) + " " + std::string(to_string(type)) + " needs " +
                                       std::to_string(need));
  if (!std::isfinite(params.rescale_slope) || params.rescale_slope == 0 || !std::isfinite(params.rescale_intercept))
    throw_bad_input(params.source, "rescale slope must be finite and non-zero, intercept finite");
  Volume volume;
  volume.source = params.source;
  volume.dims = dims;
  volume.type = type;
  volume.rescale_slope = params.rescale_slope;
  volume.rescale_intercept = params.rescale_intercept;
  glm::dmat3 axes;
  // Unit columns, so that spacing alone sets the step (a zero column becomes NaN, which set_axes rejects).
  for (int c = 0; c < 3; ++c) axes[c] = params.direction[c] / glm::length(params.direction[c]) * params.spacing[c];
  detail::set_axes(volume, axes);
  detail::set_first_sample(volume, params.first_sample);
  volume.voxels = std::move(voxels);
  update_stored_range(volume);
  return volume;
}

}  // namespace lamina
