// The voxels as typed values, for loops compiled once per voxel type (GL-free).
#pragma once

#include <cstdint>

#include "lamina/volume/volume.h"

namespace lamina {

// Calls f(const T* values) with the volume's stored values as their own type.
template <typename F>
void visit_voxels(const Volume& volume, F&& f) {
  const uint8_t* bytes = volume.voxels.data();
  switch (volume.type) {
    case VoxelType::u8: return f(reinterpret_cast<const uint8_t*>(bytes));
    case VoxelType::i8: return f(reinterpret_cast<const int8_t*>(bytes));
    case VoxelType::u16: return f(reinterpret_cast<const uint16_t*>(bytes));
    case VoxelType::i16: return f(reinterpret_cast<const int16_t*>(bytes));
    case VoxelType::u32: return f(reinterpret_cast<const uint32_t*>(bytes));
    case VoxelType::i32: return f(reinterpret_cast<const int32_t*>(bytes));
    case VoxelType::f32: return f(reinterpret_cast<const float*>(bytes));
  }
}

}  // namespace lamina
