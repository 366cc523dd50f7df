// DICOM files for the tests, written by GDCM's writer (never by hand): CT
// slices with chosen geometry, an enhanced multi-frame file with per-frame
// positions, and transcoding to GDCM's compressed transfer syntaxes.
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

namespace lamina::test {

struct DicomSliceSpec {
  int columns = 4;
  int rows = 3;
  std::vector<int16_t> pixels;                       // columns x rows, row by row; empty: a pattern
  glm::dvec3 position{0.0};                          // ImagePositionPatient
  std::array<double, 6> orientation{1, 0, 0, 0, 1, 0};
  glm::dvec2 pixel_spacing{1.0, 1.0};                // DICOM order: between rows, between columns
  double slope = 1, intercept = 0;
  std::string series_uid = "1.2.826.0.1.3680043.2.1125.1";
  std::string series_description = "lamina test";
  std::string series_number = "1";
  int instance = 1;
  std::string transfer_syntax_uid;                   // empty: explicit VR little endian
  bool image = true;                                 // false: no Rows/Columns/PixelData (a non-image object)
};

void write_dicom_slice(const std::string& path, const DicomSliceSpec& spec);

// An enhanced CT file of `positions.size()` frames: each frame's plane position
// in its per-frame functional group, orientation and pixel measures shared.
void write_dicom_enhanced(const std::string& path, const DicomSliceSpec& spec, const std::vector<glm::dvec3>& positions,
                          const std::vector<int16_t>& frames_pixels);

// Rewrites `in` in another transfer syntax through GDCM's codecs.
void transcode_dicom(const std::string& in, const std::string& out, const std::string& transfer_syntax_uid);

}  // namespace lamina::test
