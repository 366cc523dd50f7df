// Test volumes for the paging tests: random voxels, so that any misplaced
// voxel changes a range, a page or a coarse sample.
#pragma once

#include <cstring>
#include <random>

#include "lamina/volume/volume.h"

namespace lamina::test {

// Random voxels of `type` (integers: every byte random; f32: uniform in
// [-5, 5]), a rescale for the integer types, anisotropic spacing and an
// origin off zero; choose `dims` that no brick or page size used divides.
inline Volume random_volume(VoxelType type, const glm::ivec3& dims, uint32_t seed) {
  Volume v;
  v.dims = dims;
  v.spacing = {0.7, 1.0, 1.3};
  v.origin = {-4.0, 2.5, 10.0};
  v.type = type;
  v.rescale_slope = type == VoxelType::f32 ? 1.0 : 0.5;
  v.rescale_intercept = type == VoxelType::f32 ? 0.0 : -3.0;
  v.source = "random";
  v.voxels.resize(size_t(v.voxel_count()) * voxel_size(type));
  std::mt19937 rng(seed);
  if (type == VoxelType::f32) {
    std::uniform_real_distribution<float> u(-5.0f, 5.0f);
    for (size_t i = 0; i < v.voxels.size(); i += 4) {
      const float f = u(rng);
      std::memcpy(&v.voxels[i], &f, 4);
    }
  } else {
    for (uint8_t& b : v.voxels) b = uint8_t(rng());
  }
  update_stored_range(v);
  return v;
}

}  // namespace lamina::test
