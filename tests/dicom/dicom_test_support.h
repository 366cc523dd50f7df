// What the DICOM tests share: pydicom's scanner files, and the CT head written as an oblique DICOM series.
#pragma once

#include <glm/mat3x3.hpp>
#include <string>

#include "lamina/volume/volume.h"

namespace lamina::test {

// pydicom's test files (Debian's python3-pydicom), or "" when absent.
std::string pydicom_file(const std::string& name);

// The rotation and first-sample position the round trip writes the CT head with.
glm::dmat3 round_trip_rotation();
inline constexpr double kRoundTripShift[3] = {12.5, -30.25, 100.75};

// Writes `volume` (i16) as one DICOM file per slice into `dir` with direction
// round_trip_rotation(), sample (0, 0, 0) at kRoundTripShift, file names in
// shuffled order, optionally transcoded to `transfer_syntax_uid`.
void write_round_trip_series(const Volume& volume, const std::string& dir, const std::string& transfer_syntax_uid = "");

// `volume` as the same placement would give it: what reading the series back must equal.
Volume round_trip_expected(const Volume& volume);

}  // namespace lamina::test

#define LAMINA_REQUIRE_PYDICOM(var, name)                                                                  \
  const std::string var = ::lamina::test::pydicom_file(name);                                             \
  if (var.empty()) GTEST_SKIP() << "pydicom's test file " << (name) << " is absent (install python3-pydicom)"
