// File values to lamina's stored voxels (native byte order, f64 stored as
// f32, one component of a tuple or its magnitude), with the stored range and
// the NaN policy (SPEC 1): all at once or one piece at a time.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "lamina/volume/volume.h"

namespace lamina::detail {

// A scalar type as a file stores it: one of lamina's voxel types, or f64,
// which lamina stores as f32 (with a note).
struct FileType {
  VoxelType type = VoxelType::u8;
  bool f64 = false;
  size_t size() const { return f64 ? 8 : voxel_size(type); }
};

// Sets volume.type from `file_type`, allocates voxel_count() samples and
// fills them from `bytes` (file order, `big_endian` or not) in native order,
// converting f64 to f32; then computes the stored range (NaN policy).
// `bytes` must hold at least voxel_count() * file_type.size() bytes.
void store_voxels(Volume& volume, std::string_view bytes, FileType file_type, bool big_endian);

// store_voxels for tuples of `components` values (x fastest): sample n is
// component `component` of tuple n, or for component < 0 the tuple's
// magnitude (Euclidean norm, as ParaView colours a vector array), stored as
// f32. One component is store_voxels itself.
void store_tuples(Volume& volume, std::string_view bytes, FileType file_type, bool big_endian, int components,
                  int component);

// store_tuples one piece at a time: file-order bytes in (any split, a tuple
// may straddle two pieces), lamina's stored voxels out, with the stored range
// and the same checks and values as store_tuples.
class VoxelConverter {
 public:
  VoxelConverter(std::string source, FileType type, bool big_endian, int components, int component);
  VoxelType stored_type() const { return stored_; }
  using VoxelSink = std::function<void(const uint8_t* voxels, size_t bytes)>;
  void push(std::string_view bytes, const VoxelSink& out);
  uint64_t voxels() const { return count_; }
  ValueRange range() const { return {lo_, hi_}; }

 private:
  void convert(const uint8_t* tuple, uint8_t* out);
  void update_range(const uint8_t* voxels, size_t n);  // and counts them
  std::string source_;
  FileType type_;
  bool swap_ = false;
  int components_ = 1, component_ = -1;
  VoxelType stored_ = VoxelType::u8;
  std::string carry_;
  std::vector<uint8_t> batch_;
  uint64_t count_ = 0;
  double lo_ = INFINITY, hi_ = -INFINITY;
};

}  // namespace lamina::detail
