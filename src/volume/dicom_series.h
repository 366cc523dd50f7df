// DICOM series assembly: from the headers of a folder's images to one volume
// (grouping by series, order and spacing from the positions, consistency
// checks, rescale). GDCM-free: dicom.cpp reads the files with GDCM and hands
// their headers and decoded pixels to these functions, which the tests and the
// fuzzer also call directly.
//
// Frames: DICOM's patient frame (LPS, mm) is lamina's world frame, as SPEC 1
// keeps every file's own frame (docs/spec.md section 1).
#pragma once

#include <array>
#include <functional>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lamina/volume/volume.h"

namespace lamina {

// One 2-D image as its header describes it: a single-frame file, or one frame of a multi-frame file.
struct DicomImage {
  std::string file;                  // named in messages
  int frame = 0;                     // frame index in a multi-frame file
  int frames_in_file = 1;            // frames the file's pixel data holds
  std::string series_uid;            // (0020,000E)
  std::string series_description;    // (0008,103E)
  std::string series_number;         // (0020,0011)
  std::string modality;              // (0008,0060)
  int columns = 0;                   // samples along a row (i)
  int rows = 0;                      // rows (j)
  int samples_per_pixel = 1;
  int bits_allocated = 16;
  int bits_stored = 16;
  int high_bit = 15;
  bool is_signed = false;            // PixelRepresentation 1
  // PixelSpacing (0028,0030) in DICOM's order: between rows (along the
  // column direction), then between columns (along the row direction).
  std::optional<glm::dvec2> pixel_spacing;
  std::optional<glm::dvec3> position;              // ImagePositionPatient: centre of the first pixel
  std::optional<std::array<double, 6>> orientation;  // ImageOrientationPatient: row direction, column direction
  double slice_spacing = 0;          // SpacingBetweenSlices, else SliceThickness (0: absent): a lone slice's depth
  double slope = 1;                  // RescaleSlope (DoseGridScaling for RT dose)
  double intercept = 0;              // RescaleIntercept
};

// The images of one SeriesInstanceUID, in the order they were found.
struct DicomSeries {
  std::string uid;
  std::string description;
  std::string number;
  std::string modality;
  std::vector<DicomImage> images;
};

// Groups images by SeriesInstanceUID, series ordered by SeriesNumber (numerically) then UID.
std::vector<DicomSeries> group_dicom_series(std::vector<DicomImage> images);

// "1: MR 'T/S/C RF FAST PILOT' 256x256, 3 images, UID 1.2.3": one entry of a listing (index from 1).
std::string describe_dicom_series(const DicomSeries& series, size_t index);

// The series `choice` names: its position in the list (1-based) or its UID;
// an empty choice is the only series. Otherwise a bad-input error naming
// `source` that lists the series (several series and no choice) or a usage
// error (a choice that matches none).
const DicomSeries& choose_dicom_series(const std::vector<DicomSeries>& series, const std::string& choice,
                                       const std::string& source);

struct DicomAssembleParams {
  // Relative tolerance of the gaps between slice positions: a gap may differ
  // from the median gap by this fraction (plus 1e-3 mm for rounded positions).
  double spacing_tolerance = 0.01;
  // Directions and pixel spacings must agree to this much (unit vectors, mm).
  double orientation_tolerance = 1e-4;
  uint64_t max_bytes = kMaxVolumeBytes;
};

// The decoded pixel data of an image's file: every frame, native byte order,
// BitsAllocated bits per sample (bits packed for BitsAllocated 1).
using DicomPixels = std::function<std::string_view(const DicomImage& image)>;

// One volume from a series: images sorted by their position projected on the
// slice normal (row x column direction), spacing from the positions, in-plane
// spacing from PixelSpacing, directions from ImageOrientationPatient, the box
// corner half a voxel before the first pixel. Stored values keep their type
// with the rescale as the volume's; where slices differ in rescale the volume
// holds data values as f32. Throws a bad-input error naming the offending
// file for mixed sizes, orientations, pixel spacings or pixel formats,
// positions off the slice normal, duplicate positions, missing slices and
// uneven spacing. `source` names the volume.
Volume assemble_dicom_series(const DicomSeries& series, const std::string& source, const DicomPixels& pixels,
                             const DicomAssembleParams& params = {});

}  // namespace lamina
