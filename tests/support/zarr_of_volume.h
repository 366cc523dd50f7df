// An in-memory volume written as OME-Zarr by lamina convert's writer, slab by slab.
#pragma once

#include <string>
#include <vector>

#include "lamina/volume/zarr_writer.h"

namespace lamina::test {

inline ConvertStats write_zarr_of(const Volume& whole, const std::string& path, const ConvertParams& params) {
  return write_ome_zarr(whole, [&](int z, int n) {
    Volume slab = volume_geometry(whole);
    slab.dims.z = n;
    const size_t plane = size_t(whole.dims.x) * size_t(whole.dims.y) * voxel_size(whole.type);
    slab.voxels = VoxelBuffer(std::vector<uint8_t>(whole.voxels.begin() + ptrdiff_t(plane * size_t(z)),
                                                   whole.voxels.begin() + ptrdiff_t(plane * size_t(z + n))));
    return slab;
  }, path, params);
}

}  // namespace lamina::test
