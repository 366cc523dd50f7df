// DICOM files on disk: scanner files shipped with pydicom (values checked
// against pydicom's own decoding), the CT head written as an oblique series by
// GDCM and read back, and malformed series written by GDCM.
#include <gtest/gtest.h>

#include <filesystem>
#include <glm/geometric.hpp>

#include "lamina/common/error.h"
#include "dicom/dicom_test_support.h"
#include "dicom/dicom_writer.h"
#include "support/test_support.h"
#include "lamina/volume/dicom.h"

namespace lamina {
namespace {

namespace fs = std::filesystem;

double stored_sum(const Volume& v, int k) {
  double sum = 0;
  for (int j = 0; j < v.dims.y; ++j)
    for (int i = 0; i < v.dims.x; ++i) sum += stored_value(v, i, j, k);
  return sum;
}

std::string read_error(const std::string& path, const std::string& series = "") {
  try {
    DicomParams params;
    params.series = series;
    read_dicom(path, params);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::bad_input) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    return e.what();
  }
  return "(no error)";
}

// Sums and sample (i 2, j 1) per slice below are pydicom 2.3.1's pixel_array of the same files.
TEST(DicomFiles, CtSeriesFromAScannerSortsByPosition) {
  LAMINA_REQUIRE_PYDICOM(dir, "dicomdirtests/98892001/CT5N");
  const Volume v = read_dicom(dir);
  EXPECT_EQ(v.dims, glm::ivec3(16, 16, 5));
  EXPECT_NEAR(v.spacing.x, 0.488281, 1e-9);
  EXPECT_NEAR(v.spacing.z, 2.5, 1e-9);
  EXPECT_EQ(v.type, VoxelType::i16);
  EXPECT_EQ(v.rescale_intercept, -1024);
  // Slice 0 is the lowest z (file 3353, z -1.2375); the files' names run the other way.
  const glm::dvec3 first = volume_to_world(v, 0.5 * v.spacing);
  EXPECT_NEAR(glm::length(first - glm::dvec3(-72.199997, -143.0, -1.2375)), 0, 1e-6);
  const double sums[5] = {244550, 252443, 251180, 213780, 171447};
  const int samples[5] = {981, 962, 976, 992, 1001};
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(stored_sum(v, k), sums[k]) << "slice " << k;
    EXPECT_EQ(stored_value(v, 2, 1, k), samples[k]) << "slice " << k;
  }
}

TEST(DicomFiles, SingleFilesInEveryTransferSyntaxGdcmDecodes) {
  LAMINA_REQUIRE_PYDICOM(mr, "MR_small.dcm");
  const Volume reference = read_dicom(mr);
  EXPECT_EQ(reference.dims, glm::ivec3(64, 64, 1));
  EXPECT_EQ(stored_sum(reference, 0), 2125338);
  EXPECT_EQ(stored_value(reference, 2, 1, 0), 907);
  // Lossless encodings of the same image decode to the same voxels.
  for (const char* name : {"MR_small_implicit.dcm", "MR_small_bigendian.dcm", "MR_small_expb.dcm", "MR_small_RLE.dcm",
                           "MR_small_jpeg_ls_lossless.dcm", "MR_small_jp2klossless.dcm", "MR_small_padded.dcm"}) {
    const std::string path = test::pydicom_file(name);
    if (path.empty()) continue;
    const Volume v = read_dicom(path);
    EXPECT_EQ(v.dims, reference.dims) << name;
    EXPECT_EQ(v.voxels, reference.voxels) << name;
    EXPECT_NEAR(glm::length(v.origin - reference.origin), 0, 1e-9) << name;
  }
  LAMINA_REQUIRE_PYDICOM(ct, "CT_small.dcm");
  const Volume c = read_dicom(ct);
  EXPECT_EQ(stored_sum(c, 0), 14826310);
  EXPECT_EQ(stored_value(c, 2, 1, 0), 157);
  EXPECT_EQ(data_range(c).min, 128 - 1024);
}

TEST(DicomFiles, CompressedScannerFilesDecode) {
  // JPEG 2000 CT and JPEG extended 12-bit NM: pydicom cannot decode them here, so dims
  // and ranges (CT numbers in HU); deflate against pydicom's values.
  LAMINA_REQUIRE_PYDICOM(j2k, "693_J2KI.dcm");
  const Volume v = read_dicom(j2k);
  EXPECT_EQ(v.dims, glm::ivec3(512, 512, 1));
  EXPECT_LT(data_range(v).min, -900);
  EXPECT_GT(data_range(v).max, 1000);
  LAMINA_REQUIRE_PYDICOM(deflate, "image_dfl.dcm");
  const Volume d = read_dicom(deflate);
  EXPECT_EQ(stored_sum(d, 0), 33322688);
  EXPECT_EQ(stored_value(d, 2, 1, 0), 213);
  EXPECT_EQ(stored_value(d, 200, 300, 0), 138);
  for (const char* name : {"JPGExtended.dcm", "JPEG2000.dcm", "J2K_pixelrep_mismatch.dcm"}) {
    const std::string path = test::pydicom_file(name);
    if (path.empty()) continue;
    const Volume f = read_dicom(path);
    EXPECT_EQ(f.dims.z, 1) << name;
    EXPECT_GT(f.stored_range.max, f.stored_range.min) << name;
  }
}

TEST(DicomFiles, MultiFrameFiles) {
  // RT dose: 15 frames placed by GridFrameOffsetVector, scaled by DoseGridScaling; in three encodings.
  for (const char* name : {"rtdose.dcm", "rtdose_expb.dcm", "rtdose_rle.dcm"}) {
    LAMINA_REQUIRE_PYDICOM(path, name);
    const Volume v = read_dicom(path);
    EXPECT_EQ(v.dims, glm::ivec3(10, 10, 15)) << name;
    EXPECT_NEAR(v.spacing.z, 5, 1e-9) << name;
    EXPECT_EQ(v.rescale_slope, 1e-6) << name;
    double sum = 0;
    for (int k = 0; k < 15; ++k) sum += stored_sum(v, k);
    EXPECT_EQ(sum, 1519910000) << name;
    EXPECT_EQ(stored_value(v, 2, 1, 0), 1193000) << name;
  }
  // An enhanced segmentation (1-bit, per-frame functional groups).
  LAMINA_REQUIRE_PYDICOM(seg, "liver_1frame.dcm");
  const Volume s = read_dicom(seg);
  EXPECT_EQ(s.dims, glm::ivec3(512, 512, 1));
  EXPECT_EQ(stored_sum(s, 0), 36233);
  LAMINA_REQUIRE_PYDICOM(seg_be, "liver_expb_1frame.dcm");
  EXPECT_EQ(read_dicom(seg_be).voxels, s.voxels);
}

TEST(DicomFiles, ScannerFoldersThatAreNotOneVolume) {
  LAMINA_REQUIRE_PYDICOM(scouts, "dicomdirtests/98892001/CT2N");
  EXPECT_NE(read_error(scouts).find("mixed orientations"), std::string::npos);
  LAMINA_REQUIRE_PYDICOM(mr700, "dicomdirtests/98892003/MR700");
  EXPECT_NE(read_error(mr700).find("/MR700/4528: ImageOrientationPatient differs from"), std::string::npos);
  LAMINA_REQUIRE_PYDICOM(gap, "dicomdirtests/77654033/CT2");
  EXPECT_NE(read_error(gap).find("/CT2/17136: missing slices: gap of 202.5 mm"), std::string::npos);
  LAMINA_REQUIRE_PYDICOM(mr2, "dicomdirtests/98892003/MR2");
  EXPECT_NE(read_error(mr2).find("MR2: 3 series, choose one with --series N or UID: 1: MR 'T/S/C RF FAST PILOT'"),
            std::string::npos);
  DicomParams third;
  third.series = "3";
  EXPECT_EQ(read_dicom(mr2, third).dims, glm::ivec3(16, 16, 1));
  LAMINA_REQUIRE_PYDICOM(plan, "rtplan.dcm");
  EXPECT_NE(read_error(plan).find("rtplan.dcm: DICOM file without an image"), std::string::npos);
  LAMINA_REQUIRE_PYDICOM(rgb, "SC_rgb_rle.dcm");
  EXPECT_NE(read_error(rgb).find("SC_rgb_rle.dcm: SamplesPerPixel 3 (colour) is not supported"), std::string::npos);
}

TEST(DicomFiles, RoundTripOfTheCtHeadAsAnObliqueSeries) {
  const std::string head = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Volume source = read_volume(head);
  const Volume expected = test::round_trip_expected(source);
  // Uncompressed, then through GDCM's lossless encoders.
  for (const std::string ts : {"", "1.2.840.10008.1.2.5", "1.2.840.10008.1.2.4.70", "1.2.840.10008.1.2.4.80",
                               "1.2.840.10008.1.2.4.90"}) {
    const std::string dir = test::scratch_dir("dicom-round-trip" + ts);
    test::write_round_trip_series(source, dir, ts);
    const Volume v = read_dicom(dir);
    EXPECT_EQ(v.dims, expected.dims) << ts;
    EXPECT_EQ(v.type, VoxelType::i16) << ts;
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(v.spacing[a], expected.spacing[a], 1e-7) << ts;
      EXPECT_NEAR(glm::length(v.direction[a] - expected.direction[a]), 0, 1e-8) << ts;
    }
    EXPECT_NEAR(glm::length(v.origin - expected.origin), 0, 1e-6) << ts;
    EXPECT_EQ(v.voxels, expected.voxels) << ts;  // every voxel
    fs::remove_all(dir);
  }
}

TEST(DicomFiles, EnhancedMultiFrameWithPerFramePositions) {
  const std::string dir = test::scratch_dir("dicom-enhanced");
  test::DicomSliceSpec spec;
  spec.columns = 3;
  spec.rows = 2;
  spec.pixel_spacing = glm::dvec2(0.7, 0.6);
  spec.intercept = -1000;
  // Frames stored out of order: z 6, 0, 2, 4; frame f holds f * 10 + n.
  const std::vector<glm::dvec3> positions = {{1, 2, 6}, {1, 2, 0}, {1, 2, 2}, {1, 2, 4}};
  std::vector<int16_t> pixels;
  for (int f = 0; f < 4; ++f)
    for (int n = 0; n < 6; ++n) pixels.push_back(int16_t(f * 10 + n));
  test::write_dicom_enhanced(dir + "/enhanced.dcm", spec, positions, pixels);
  const Volume v = read_dicom(dir + "/enhanced.dcm");
  EXPECT_EQ(v.dims, glm::ivec3(3, 2, 4));
  EXPECT_NEAR(v.spacing.x, 0.6, 1e-12);
  EXPECT_NEAR(v.spacing.y, 0.7, 1e-12);
  EXPECT_NEAR(v.spacing.z, 2, 1e-12);
  EXPECT_EQ(v.rescale_intercept, -1000);
  const int frame_at[4] = {1, 2, 3, 0};  // slice k comes from this frame
  for (int k = 0; k < 4; ++k) EXPECT_EQ(stored_value(v, 1, 1, k), frame_at[k] * 10 + 4) << "slice " << k;
  // The same file inside a folder is the same series.
  EXPECT_EQ(read_dicom(dir).voxels, v.voxels);
}

}  // namespace
}  // namespace lamina
