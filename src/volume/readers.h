// Volume file readers. Each returns a Volume or throws lamina::Error
// (ErrorKind::bad_input) with a one-line message naming the file and the problem.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lamina/common/progress.h"
#include "lamina/volume/volume.h"

namespace lamina {

// Headerless raw data: the caller says what it holds.
struct RawParams {
  glm::ivec3 dims{0};
  VoxelType type = VoxelType::u8;
  glm::dvec3 spacing{1.0};
  bool big_endian = false;
};

inline constexpr int kMagnitude = -1;

// What every reader may be asked to refuse, and which array to read.
struct ReadParams {
  // Voxel data a reader must hold in memory (decoded in memory, not mapped or
  // cached) beyond this is rejected before allocation; with memory_mb set,
  // the smaller of the two. Mapped and cached files are bounded by the disk.
  uint64_t max_bytes = kMaxVolumeBytes;
  // Host memory budget in MB (--memory; 0: none given), see volume/mapped_file.h.
  int64_t memory_mb = 0;
  // false: a memory-mapped file's stored range is not found on opening
  // (the one pass over all its voxels); the caller finds it from what it
  // reads, as the ranks of a distributed run do from their shares.
  bool find_stored_range = true;
  // Voxels that need decoding (compression, byte order, f64) are decoded once
  // into the cache and mapped when they take at least cache_min_bytes, or
  // more than half of memory_mb (volume/voxel_cache.h); smaller ones in memory.
  uint64_t cache_min_bytes = uint64_t(256) << 20;
  std::string cache_dir;  // "": $LAMINA_CACHE_DIR, else $XDG_CACHE_HOME/lamina, else ~/.cache/lamina
  bool allow_data_files = true;          // false: a detached NRRD header's `data file` is an error (fuzzing)
  // VTK formats: the array to read ("": the Scalars attribute, else the first
  // one-component array, point data before cell data) and, for several
  // components, which one (kMagnitude: the Euclidean norm, as ParaView shows it).
  std::string array;
  int component = kMagnitude;
  // DICOM: the series to read from a folder holding several, by its index in
  // `lamina info`'s list or its SeriesInstanceUID ("": the only one).
  std::string dicom_series;
  // OME-Zarr: the multiscale level (0: full resolution); OME-Zarr and HDF5:
  // the channel and time point of data with c and t axes (-1: none chosen,
  // which is an error where the axis holds more than one).
  int level = 0;
  int channel = -1;
  int time = -1;
  // OME-Zarr and HDF5: read_volume reads the samples into memory (whole), or
  // leaves them in their chunks (Volume::chunks) for a renderer that pages
  // (in_place), or does so when they exceed what may be held in memory
  // (in_core_cap) or chunked_page_bytes when that is not 0 (when_large: what
  // `lamina render` and the viewer ask, with the texture budget there).
  enum class ChunkedReading { whole, when_large, in_place };
  ChunkedReading chunked_reading = ChunkedReading::whole;
  uint64_t chunked_page_bytes = 0;
  // Hears "reading" (bytes of the file read) and "decompressing" (bytes inflated).
  ProgressFn progress;
};

// NRRD: attached (.nrrd) and detached (.nhdr) headers, raw and gzip encodings,
// both endians, sizes / spacings / space directions / space origin.
Volume read_nrrd(const std::string& path, const ReadParams& params = {});
// NIfTI-1 and NIfTI-2, .nii and .nii.gz; scl_slope/scl_inter; sform, else qform.
Volume read_nifti(const std::string& path, const ReadParams& params = {});
// VTK XML ImageData (.vti): ascii, binary (base64) and appended (raw, base64)
// data, the zlib, LZ4 and LZMA compressors, UInt32/UInt64 headers,
// Origin/Spacing/Direction, point or cell data, any number of components.
Volume read_vti(const std::string& path, const ReadParams& params = {});
// VTK's parallel ImageData (.pvti) with its piece files (.vti).
Volume read_pvti(const std::string& path, const ReadParams& params = {});
// VTK's legacy format (.vtk), DATASET STRUCTURED_POINTS, ASCII or BINARY.
Volume read_vtk_legacy(const std::string& path, const ReadParams& params = {});
Volume read_raw(const std::string& path, const RawParams& raw, const ReadParams& params = {});

// The same readers on file contents already in memory; `source` names the
// file in messages (a detached NRRD header's data file is found next to it).
Volume read_nrrd_memory(std::string_view bytes, const std::string& source, const ReadParams& params = {});
Volume read_nifti_memory(std::string_view bytes, const std::string& source, const ReadParams& params = {});
Volume read_vti_memory(std::string_view bytes, const std::string& source, const ReadParams& params = {});
Volume read_vtk_legacy_memory(std::string_view bytes, const std::string& source, const ReadParams& params = {});
Volume read_raw_memory(std::string_view bytes, const std::string& source, const RawParams& raw,
                       const ReadParams& params = {});

// A .pvti read in parts, so that each rank of a distributed run reads only
// the piece files its region overlaps: the layout from the .pvti alone, then
// any box of samples. `read_piece` gives a piece file's bytes from its path
// (the Source attribute, relative to the .pvti's folder).
struct PvtiPiece {
  glm::ivec3 first{0};                 // the piece's samples in the whole volume: [first, first + dims)
  glm::ivec3 dims{0};
  std::array<int64_t, 6> extent{};     // its Extent, as the file gives it
  std::string path;                    // its .vti file
};
struct PvtiLayout {
  std::string source;                  // the .pvti
  glm::ivec3 dims{0};                  // samples of the whole volume
  bool cell = false;                   // the chosen array is cell data
  // VTK's placement: point index p sits at origin + direction (p * spacing).
  glm::dvec3 origin{0.0};
  glm::dvec3 spacing{1.0};
  glm::dmat3 direction{1.0};
  bool has_direction = false;          // VTK 9.1 writes Direction in the piece files only
  std::array<int64_t, 6> whole_extent{};
  std::vector<PvtiPiece> pieces;
  std::vector<VolumeArray> arrays;
  std::string array;              // the chosen array, as Volume::array
};
PvtiLayout read_pvti_layout(std::string_view bytes, const std::string& source, const ReadParams& params = {});
using PieceReader = std::function<std::string(const std::string& path)>;
// Samples [first, first + dims) of the whole volume, placed where they sit in it.
Volume read_pvti_region(const PvtiLayout& layout, const glm::ivec3& first, const glm::ivec3& dims,
                        const ReadParams& params = {}, const PieceReader& read_piece = {});

// The readers given a path map what they can: where the file's bytes are the
// voxels lamina keeps (raw, NRRD raw encoding attached or detached, .nii, VTI
// appended raw data without a compressor; native byte order, one component,
// not f64), Volume::voxels is a view of a read-only mapping of the file, and
// files that need decoding and are large are read through the cache (a
// mapping too). Nothing is copied, so a process that reads only a box of such
// a volume reads only that box from the disk (what lamina-mpi's ranks rely on).
//
// Picks the reader by extension (.nrrd, .nhdr, .nii, .nii.gz, .vti, .pvti,
// .vtk; OME-Zarr and HDF5 through volume/chunked_volume.h); `raw` set means the file is raw whatever its name. A folder or a
// DICOM file is read as a DICOM series (volume/dicom.h), ReadParams::
// dicom_series choosing one.
Volume read_volume(const std::string& path, const std::optional<RawParams>& raw = std::nullopt,
                   const ReadParams& params = {});

}  // namespace lamina
