// Volume file readers. Each returns a Volume or throws lamina::Error
// (ErrorKind::bad_input) with a one-line message naming the file and the problem.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "volume/volume.h"

namespace lamina {

// Headerless raw data: the caller says what it holds.
struct RawParams {
  glm::ivec3 dims{0};
  VoxelType type = VoxelType::u8;
  glm::dvec3 spacing{1.0};
  bool big_endian = false;
};

// What every reader may be asked to refuse.
struct ReadParams {
  uint64_t max_bytes = kMaxVolumeBytes;  // larger voxel data is rejected before allocation
  bool allow_data_files = true;          // false: a detached NRRD header's `data file` is an error (fuzzing)
};

// NRRD: attached (.nrrd) and detached (.nhdr) headers, raw and gzip encodings,
// both endians, sizes / spacings / space directions / space origin.
Volume read_nrrd(const std::string& path);
// NIfTI-1 and NIfTI-2, .nii and .nii.gz; scl_slope/scl_inter; sform, else qform.
Volume read_nifti(const std::string& path);
// VTK XML ImageData (.vti): ascii, binary (base64) and appended (raw, base64)
// data, vtkZLibDataCompressor, UInt32/UInt64 headers, Origin/Spacing/Direction.
Volume read_vti(const std::string& path);
Volume read_raw(const std::string& path, const RawParams& params);

// The same readers on file contents already in memory; `source` names the
// file in messages (a detached NRRD header's data file is found next to it).
Volume read_nrrd_memory(std::string_view bytes, const std::string& source, const ReadParams& params = {});
Volume read_nifti_memory(std::string_view bytes, const std::string& source, const ReadParams& params = {});
Volume read_vti_memory(std::string_view bytes, const std::string& source, const ReadParams& params = {});
Volume read_raw_memory(std::string_view bytes, const std::string& source, const RawParams& raw,
                       const ReadParams& params = {});

// Picks the reader by extension (.nrrd, .nhdr, .nii, .nii.gz, .vti); `raw`
// set means the file is raw whatever its name. A folder or a DICOM file is
// read as a DICOM series (volume/dicom.h), `dicom_series` choosing one.
Volume read_volume(const std::string& path, const std::optional<RawParams>& raw = std::nullopt,
                   const std::string& dicom_series = "");

}  // namespace lamina
