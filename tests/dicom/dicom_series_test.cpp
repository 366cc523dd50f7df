// Series assembly on headers alone (no files, no GDCM): order, spacing,
// directions, rescale, and the refusals, each naming the offending image.
#include <gtest/gtest.h>

#include <cstring>
#include <glm/geometric.hpp>

#include "lamina/common/error.h"
#include "lamina/volume/dicom_series.h"

namespace lamina {
namespace {

// A 3 x 2 i16 slice at `position`, its pixels k * 100 + n (n = row-major index).
DicomImage slice(const std::string& file, glm::dvec3 position, int k) {
  DicomImage image;
  image.file = file;
  image.series_uid = "1.2.3";
  image.columns = 3;
  image.rows = 2;
  image.is_signed = true;
  image.pixel_spacing = glm::dvec2(0.5, 0.25);  // between rows, between columns
  image.position = position;
  image.orientation = std::array<double, 6>{1, 0, 0, 0, 1, 0};
  image.series_number = std::to_string(k);
  return image;
}

std::string pixels_of(const DicomImage& image) {
  const int k = std::stoi(image.series_number);  // the slice's true index, kept in a spare field
  std::string bytes(size_t(image.columns * image.rows * 2), '\0');
  for (int n = 0; n < image.columns * image.rows; ++n) {
    const int16_t v = int16_t(k * 100 + n);
    std::memcpy(bytes.data() + 2 * n, &v, 2);
  }
  return bytes;
}

Volume assemble(const std::vector<DicomImage>& images, const DicomAssembleParams& params = {}) {
  DicomSeries series;
  series.images = images;
  std::vector<std::string> held;
  held.reserve(images.size());
  return assemble_dicom_series(
      series, "dir",
      [&](const DicomImage& image) -> std::string_view { return held.emplace_back(pixels_of(image)); }, params);
}

std::string error_of(const std::vector<DicomImage>& images) {
  try {
    assemble(images);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::bad_input);
    return e.what();
  }
  return "(no error)";
}

TEST(DicomSeries, SortsByPositionAlongTheNormalAndTakesSpacingFromPositions) {
  // Files in a shuffled order; positions 2.5 mm apart along z, first sample at (10, 20, 30).
  const std::vector<DicomImage> images = {slice("c", {10, 20, 35}, 2), slice("a", {10, 20, 30}, 0),
                                          slice("d", {10, 20, 37.5}, 3), slice("b", {10, 20, 32.5}, 1)};
  const Volume v = assemble(images);
  EXPECT_EQ(v.dims, glm::ivec3(3, 2, 4));
  // PixelSpacing is (between rows, between columns): x takes the second value.
  EXPECT_DOUBLE_EQ(v.spacing.x, 0.25);
  EXPECT_DOUBLE_EQ(v.spacing.y, 0.5);
  EXPECT_NEAR(v.spacing.z, 2.5, 1e-12);
  EXPECT_EQ(v.type, VoxelType::i16);
  // The box corner is half a voxel before the first pixel's centre.
  EXPECT_NEAR(glm::length(v.origin - glm::dvec3(10 - 0.125, 20 - 0.25, 30 - 1.25)), 0, 1e-12);
  for (int k = 0; k < 4; ++k)
    for (int n = 0; n < 6; ++n) EXPECT_EQ(stored_value(v, n % 3, n / 3, k), k * 100 + n);
}

TEST(DicomSeries, ObliqueOrientationGivesTheDirectionsAndNormal) {
  const double c = std::cos(0.3), s = std::sin(0.3);
  const glm::dvec3 row(c, s, 0), column(0, 0, -1);  // a tilted coronal plane
  const glm::dvec3 normal = glm::cross(row, column);
  std::vector<DicomImage> images;
  for (int k : {2, 0, 1}) {
    DicomImage image = slice("f" + std::to_string(k), glm::dvec3(1, 2, 3) + 1.25 * k * normal, k);
    image.orientation = std::array<double, 6>{row.x, row.y, row.z, column.x, column.y, column.z};
    images.push_back(image);
  }
  const Volume v = assemble(images);
  EXPECT_NEAR(glm::length(v.direction[0] - row), 0, 1e-12);
  EXPECT_NEAR(glm::length(v.direction[1] - column), 0, 1e-12);
  EXPECT_NEAR(glm::length(v.direction[2] - normal), 0, 1e-12);
  EXPECT_NEAR(v.spacing.z, 1.25, 1e-12);
  EXPECT_EQ(stored_value(v, 0, 0, 2), 200);
  // The first sample's world position is the first slice's ImagePositionPatient.
  const glm::dvec3 first = volume_to_world(v, 0.5 * v.spacing);
  EXPECT_NEAR(glm::length(first - glm::dvec3(1, 2, 3)), 0, 1e-12);
}

TEST(DicomSeries, SharedRescaleStaysTheVolumesAndMixedRescaleBecomesDataValues) {
  std::vector<DicomImage> images = {slice("a", {0, 0, 0}, 0), slice("b", {0, 0, 1}, 1)};
  for (DicomImage& image : images) image.intercept = -1024;
  Volume v = assemble(images);
  EXPECT_EQ(v.type, VoxelType::i16);
  EXPECT_EQ(v.rescale_intercept, -1024);
  EXPECT_EQ(data_value(v, 1, 0, 1), 101 - 1024);

  images[1].slope = 2;
  v = assemble(images);
  EXPECT_EQ(v.type, VoxelType::f32);
  EXPECT_EQ(data_value(v, 1, 0, 0), 1 - 1024);
  EXPECT_EQ(data_value(v, 1, 0, 1), 2 * 101 - 1024);
}

TEST(DicomSeries, BitsStoredAndHighBitMaskAndSignExtend) {
  // 12 bits stored at bits 4..15 of each 16-bit word, signed; the low bits carry junk.
  DicomImage image = slice("a", {0, 0, 0}, 0);
  image.columns = 2;
  image.rows = 1;
  image.bits_stored = 12;
  image.high_bit = 15;
  DicomSeries series;
  series.images = {image};
  const uint16_t words[2] = {uint16_t((0xfff << 4) | 0x9), uint16_t((0x7ff << 4) | 0x3)};  // -1 and 2047
  const std::string bytes(reinterpret_cast<const char*>(words), 4);
  const Volume v = assemble_dicom_series(series, "dir", [&](const DicomImage&) { return std::string_view(bytes); });
  EXPECT_EQ(stored_value(v, 0, 0, 0), -1);
  EXPECT_EQ(stored_value(v, 1, 0, 0), 2047);
}

TEST(DicomSeries, RefusesWhatWouldMakeAWrongVolume) {
  const auto base = [] {
    return std::vector<DicomImage>{slice("a", {0, 0, 0}, 0), slice("b", {0, 0, 1}, 1), slice("c", {0, 0, 2}, 2),
                                   slice("d", {0, 0, 3}, 3)};
  };
  std::vector<DicomImage> images = base();
  images[2].orientation = std::array<double, 6>{0, 1, 0, 0, 0, -1};
  EXPECT_EQ(error_of(images), "c: ImageOrientationPatient differs from a: mixed orientations in one series (localizers?)");

  images = base();
  images[1].columns = 4;
  EXPECT_EQ(error_of(images), "b: image size 4x2 differs from a (3x2): mixed sizes in one series");

  images = base();
  images[3].position = glm::dvec3(0, 0, 5);
  EXPECT_EQ(error_of(images), "d: missing slices: gap of 3 mm between c and d (slices 3 and 4) is 3 times the spacing "
                              "1 mm (2 missing)");

  images = base();
  images[3].position = glm::dvec3(0, 0, 3.5);
  EXPECT_EQ(error_of(images), "d: uneven slice spacing: gap of 1.5 mm between c and d (slices 3 and 4), the median gap "
                              "is 1 mm (tolerance 1%)");

  images = base();
  images[2].position = glm::dvec3(0, 0, 1);
  EXPECT_NE(error_of(images).find("duplicate position (0, 0, 1), also in b"), std::string::npos) << error_of(images);

  images = base();
  images[2].position = glm::dvec3(0.5, 0, 2);
  EXPECT_NE(error_of(images).find("c: ImagePositionPatient (0.5, 0, 2) is off the slice normal"), std::string::npos);

  images = base();
  images[0].samples_per_pixel = 3;
  EXPECT_NE(error_of(images).find("a: SamplesPerPixel 3 (colour) is not supported"), std::string::npos);

  images = base();
  images[1].position.reset();
  EXPECT_NE(error_of(images).find("b: position or orientation present in one image and not in a"), std::string::npos);

  images = base();
  images[0].position.reset();
  images[1].position.reset();
  images[2].position.reset();
  images[3].position.reset();
  EXPECT_NE(error_of(images).find("a: no ImagePositionPatient, so the 4 images"), std::string::npos);
}

TEST(DicomSeries, SpacingWithinToleranceIsAccepted) {
  // Positions written with few decimals: gaps of 1.2 and 1.3 mm around 1.25 pass at 10%.
  std::vector<DicomImage> images = {slice("a", {0, 0, 0}, 0), slice("b", {0, 0, 1.2}, 1), slice("c", {0, 0, 2.5}, 2)};
  DicomAssembleParams params;
  params.spacing_tolerance = 0.1;
  EXPECT_NEAR(assemble(images, params).spacing.z, 1.25, 1e-12);
  EXPECT_NE(error_of(images).find("uneven slice spacing"), std::string::npos);
}

TEST(DicomSeries, GroupsAndChoosesSeries) {
  DicomImage a = slice("a", {0, 0, 0}, 0), b = slice("b", {0, 0, 1}, 1), c = slice("c", {0, 0, 0}, 2);
  a.series_uid = b.series_uid = "1.2.9";
  a.series_number = b.series_number = "10";
  c.series_uid = "1.2.5";
  c.series_number = "2";
  c.series_description = "Scout";
  c.modality = "CT";
  const std::vector<DicomSeries> list = group_dicom_series({a, b, c});
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].uid, "1.2.5");  // series number 2 before 10
  EXPECT_EQ(list[1].images.size(), 2u);
  EXPECT_EQ(&choose_dicom_series(list, "2", "dir"), &list[1]);
  EXPECT_EQ(&choose_dicom_series(list, "1.2.5", "dir"), &list[0]);
  try {
    choose_dicom_series(list, "", "dir");
    FAIL() << "several series and no choice must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::bad_input);
    EXPECT_EQ(std::string(e.what()), "dir: 2 series, choose one with --series N or UID: 1: CT 'Scout' 3x2, 1 image, UID "
                                     "'1.2.5'; 2: ? '' 3x2, 2 images, UID '1.2.9'");
  }
  try {
    choose_dicom_series(list, "3", "dir");
    FAIL() << "a choice that names no series must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::usage);
  }
}

}  // namespace
}  // namespace lamina
