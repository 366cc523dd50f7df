#include "dicom/dicom_test_support.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <glm/geometric.hpp>
#include <numeric>
#include <random>

#include "dicom/dicom_writer.h"

namespace fs = std::filesystem;

namespace lamina::test {

std::string pydicom_file(const std::string& name) {
  const fs::path path = fs::path("/usr/lib/python3/dist-packages/pydicom/data/test_files") / name;
  return fs::exists(path) ? path.string() : "";
}

glm::dmat3 round_trip_rotation() {
  // 25 degrees about (1, 2, 3): oblique in every axis (Rodrigues' formula).
  const glm::dvec3 a = glm::normalize(glm::dvec3(1, 2, 3));
  const double t = 25.0 * M_PI / 180.0, c = std::cos(t), s = std::sin(t);
  glm::dmat3 r;
  for (int col = 0; col < 3; ++col) {
    glm::dvec3 e(0.0);
    e[col] = 1;
    r[col] = e * c + glm::cross(a, e) * s + a * glm::dot(a, e) * (1 - c);
  }
  return r;
}

Volume round_trip_expected(const Volume& volume) {
  Volume expected = volume;
  expected.direction = round_trip_rotation();
  const glm::dvec3 first(kRoundTripShift[0], kRoundTripShift[1], kRoundTripShift[2]);
  expected.origin = first - expected.direction * (0.5 * volume.spacing);
  return expected;
}

void write_round_trip_series(const Volume& volume, const std::string& dir, const std::string& transfer_syntax_uid) {
  fs::create_directories(dir);
  const Volume placed = round_trip_expected(volume);
  const glm::dvec3 first(kRoundTripShift[0], kRoundTripShift[1], kRoundTripShift[2]);
  std::vector<int> names(size_t(volume.dims.z));
  std::iota(names.begin(), names.end(), 0);
  std::shuffle(names.begin(), names.end(), std::mt19937(7));
  const size_t slice_samples = size_t(volume.dims.x) * volume.dims.y;
  for (int k = 0; k < volume.dims.z; ++k) {
    DicomSliceSpec spec;
    spec.columns = volume.dims.x;
    spec.rows = volume.dims.y;
    spec.pixels.resize(slice_samples);
    std::memcpy(spec.pixels.data(), volume.voxels.data() + size_t(k) * slice_samples * 2, slice_samples * 2);
    spec.position = first + placed.direction[2] * (k * volume.spacing.z);
    const glm::dvec3 row = placed.direction[0], column = placed.direction[1];
    spec.orientation = {row.x, row.y, row.z, column.x, column.y, column.z};
    spec.pixel_spacing = glm::dvec2(volume.spacing.y, volume.spacing.x);
    spec.series_description = "CT head round trip";
    spec.instance = k + 1;
    const std::string path = dir + "/IM" + std::to_string(names[size_t(k)]);
    if (transfer_syntax_uid.empty()) {
      write_dicom_slice(path, spec);
    } else {
      write_dicom_slice(path + ".raw", spec);
      transcode_dicom(path + ".raw", path, transfer_syntax_uid);
      fs::remove(path + ".raw");
    }
  }
}

}  // namespace lamina::test
