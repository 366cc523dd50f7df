// The Volume: a regular grid of scalar samples placed in world space (docs/spec.md section 1).
//
// Samples are cell-centred: sample (i, j, k) sits at
//   world = origin + direction * (((i, j, k) + 0.5) * spacing)
// and the volume's box is [0, dims * spacing] in the volume's own frame,
// i.e. origin + direction * [0, dims * spacing] in world space.
// Readers store `origin` as that box corner (half a voxel before the file's
// first sample position).
#pragma once

#include <cstdint>
#include <glm/ext/vector_int3_sized.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "lamina/common/progress.h"
#include "lamina/geometry/box.h"
#include "lamina/geometry/camera.h"
#include "lamina/volume/voxel_buffer.h"

namespace lamina {

class ChunkedVolume;

enum class VoxelType { u8, i8, u16, i16, u32, i32, f32 };

size_t voxel_size(VoxelType type);
std::string_view to_string(VoxelType type);   // "u8", "i16", "f32", ...
// Parses "u8", "uint8", "i16", "int16", "f32", "float", ...; throws a usage error naming `flag`.
VoxelType parse_voxel_type(std::string_view text, const std::string& flag);

struct ValueRange {
  double min = 0;
  double max = 0;
  double width() const { return max - min; }
};

// A data array a file holds (VTK formats hold several): what `lamina info` lists.
struct VolumeArray {
  std::string name;
  std::string centering;  // "point" or "cell"
  std::string type;       // as the file names it: "Float32", "unsigned_short", ...
  int components = 1;
};

struct Volume {
  glm::ivec3 dims{0};             // samples along x, y, z (x fastest in `voxels`)
  glm::dvec3 spacing{1.0};        // world units between samples
  glm::dvec3 origin{0.0};         // world position of the box's min corner
  glm::dmat3 direction{1.0};      // columns: unit world directions of the i, j, k axes (orthonormal)
  VoxelType type = VoxelType::u8;
  // The file's rescale: data value = slope * stored + intercept (NIfTI scl_*, DICOM-style).
  double rescale_slope = 1.0;
  double rescale_intercept = 0.0;
  ValueRange stored_range;        // min/max of the stored values (before rescale)
  // true: stored_range is a first estimate (a chunked volume opened without
  // its full pass, volume/chunked_volume.h read_chunked_in_place), not yet the exact one.
  bool stored_range_estimated = false;
  VoxelBuffer voxels;             // stored values, native byte order, x fastest then y then z
  std::string source;             // file path or phantom name, for messages
  std::vector<std::string> notes; // what the reader changed, e.g. "f64 converted to f32"
  std::vector<VolumeArray> arrays; // every array of a VTK file (empty for other formats)
  std::string array;              // the one the samples are, e.g. "velocity (magnitude)"
  // Set: the samples stay in a chunked file (OME-Zarr, HDF5; volume/chunked_volume.h)
  // and `voxels` is empty; whoever samples the volume reads the regions it
  // needs through the chunk cache (slice3d's page fills and brick ranges).
  std::shared_ptr<ChunkedVolume> chunks;

  int64_t voxel_count() const { return int64_t(dims.x) * dims.y * dims.z; }
  glm::dvec3 extent() const { return glm::dvec3(dims) * spacing; }
  // The box in the volume's own frame: [0, dims * spacing].
  Box local_box() const { return Box{glm::dvec3(0.0), extent()}; }
  size_t index(int64_t i, int64_t j, int64_t k) const {
    return size_t(i + int64_t(dims.x) * (j + int64_t(dims.y) * k));
  }
};

// The stored value of type `type` at `p` (native byte order, any alignment), as double.
double load_stored(const uint8_t* p, VoxelType type);
// The stored value of sample (i, j, k), as double (no rescale).
double stored_value(const Volume& volume, int64_t i, int64_t j, int64_t k);
// The data value (after the file's rescale) of sample (i, j, k).
double data_value(const Volume& volume, int64_t i, int64_t j, int64_t k);
// The range of data values: stored_range through the rescale (a negative slope swaps the ends).
ValueRange data_range(const Volume& volume);
// Every sample's data value as float, x fastest: the form the CPU renderers sample.
std::vector<float> data_values(const Volume& volume);

// Recomputes stored_range from the voxels; throws a bad-input error naming
// volume.source when a float voxel is NaN or infinite (SPEC 1: rejected).
// For a mapped file this pass is where its bytes are first read, so
// `progress` hears "reading" by voxels passed.
void update_stored_range(Volume& volume, const ProgressFn& progress = {});

// Checks what every reader must guarantee before voxels are allocated:
// dims > 0, the voxel count and byte size do not overflow and stay below
// `max_bytes`, spacing is finite and > 0. Throws a bad-input error naming `source`.
inline constexpr uint64_t kMaxVolumeBytes = uint64_t(16) << 30;
void check_geometry(const std::string& source, const glm::i64vec3& dims, const glm::dvec3& spacing,
                    VoxelType type, uint64_t max_bytes = kMaxVolumeBytes);

// World position of a point given in the volume's frame, and back.
glm::dvec3 volume_to_world(const Volume& volume, const glm::dvec3& local);
glm::dvec3 world_to_volume(const Volume& volume, const glm::dvec3& world);
// The bounding box of the volume's box in world space (equal to the box when direction = I).
Box world_bounds(const Volume& volume);

// The SPEC 4 camera for this volume, in world space: it looks at the box
// centre and is sized by the box's bounding sphere (not by world_bounds()).
Camera make_volume_camera(const Volume& volume, const CameraParams& params);
// A world-space camera expressed in the volume's frame, where the box is
// [0, dims * spacing]: every renderer works there.
Camera camera_in_volume_frame(const Camera& world_camera, const Volume& volume);

// sha256 of the voxel bytes as stored (hex), the proof used by the reader tests.
std::string voxel_sha256(const Volume& volume);

// Throws a bad-input error naming volume.source when its samples are left in
// their chunks (Volume::chunks): `what` ("the histogram", "mode splat") needs
// them in memory.
void require_voxels_in_memory(const Volume& volume, std::string_view what);

// Everything of a volume but its voxels (copying them first would double the peak memory).
Volume volume_geometry(const Volume& volume);

}  // namespace lamina
