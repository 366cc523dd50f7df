// `lamina` on DICOM folders: the oblique CT head series renders as the same
// volume written as NRRD does, `info --json` shows geometry and series, and
// every malformed series (written by GDCM) fails with exit code 1 and one line
// naming the file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dicom/dicom_test_support.h"
#include "dicom/dicom_writer.h"
#include "lamina/image/image.h"
#include "support/test_support.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

namespace fs = std::filesystem;

using Outcome = test::CommandOutcome;

Outcome lamina(const std::string& args) {
#ifndef LAMINA_EXE
  (void)args;
  return {};
#else
  return test::run_command(test::shell_quote(LAMINA_EXE) + " " + args);
#endif
}

#ifdef LAMINA_EXE
#define LAMINA_REQUIRE_EXE()
#else
#define LAMINA_REQUIRE_EXE() GTEST_SKIP() << "the lamina executable is not built (LAMINA_GL=OFF)"
#endif

// A NRRD of `v`'s voxels (i16) with its directions and first sample position.
void write_nrrd(const std::string& path, const Volume& v) {
  std::ofstream out(path, std::ios::binary);
  const glm::dvec3 first = volume_to_world(v, 0.5 * v.spacing);
  out.precision(17);
  out << "NRRD0004\ntype: int16\ndimension: 3\nsizes: " << v.dims.x << " " << v.dims.y << " " << v.dims.z
      << "\nspace dimension: 3\nspace directions:";
  for (int a = 0; a < 3; ++a) {
    const glm::dvec3 d = v.direction[a] * v.spacing[a];
    out << " (" << d.x << "," << d.y << "," << d.z << ")";
  }
  out << "\nspace origin: (" << first.x << "," << first.y << "," << first.z << ")\nendian: little\nencoding: raw\n\n";
  out.write(reinterpret_cast<const char*>(v.voxels.data()), std::streamsize(v.voxels.size()));
}

TEST(DicomCli, ObliqueSeriesRendersAsTheSameVolumeFromNrrd) {
  LAMINA_REQUIRE_EXE();
  const std::string head = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const std::string dir = test::scratch_dir("dicom-cli-head");
  const Volume source = read_volume(head);
  test::write_round_trip_series(source, dir + "/series");
  write_nrrd(dir + "/expected.nrrd", test::round_trip_expected(source));
  const std::string flags = " --tf ct-skin-bone --width 160 --height 160 --azimuth 30 --elevation 20 --shading";
  ASSERT_EQ(lamina("render " + dir + "/series --out " + dir + "/dicom.png" + flags).exit_code, 0);
  ASSERT_EQ(lamina("render " + dir + "/expected.nrrd --out " + dir + "/nrrd.png" + flags).exit_code, 0);
  const Image a = read_png(dir + "/dicom.png"), b = read_png(dir + "/nrrd.png");
  EXPECT_GT(covered_fraction(b), 0.1);
  const ErrorMetrics m = compare_images(a, b, {.include_alpha = false});
  // Positions pass through 10-digit decimals; measured identical, an edge pixel may round the other way.
  EXPECT_LE(m.rmse, 1e-4);
  EXPECT_LE(m.max_abs, 1.0 / 255);

  const Outcome info = lamina("info " + dir + "/series --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const nlohmann::json j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["dims"], nlohmann::json({64, 64, 93}));
  EXPECT_NEAR(j["spacing"][2].get<double>(), 1.5, 1e-7);
  EXPECT_NEAR(j["directions"][2][0].get<double>(), test::round_trip_rotation()[2][0], 1e-8);
  ASSERT_EQ(j["series"].size(), 1u);
  EXPECT_EQ(j["series"][0]["description"], "CT head round trip");
  EXPECT_EQ(j["series"][0]["modality"], "CT");
  EXPECT_EQ(j["series"][0]["slices"], 93);
  EXPECT_EQ(j["series"][0]["uid"], "1.2.826.0.1.3680043.2.1125.1");
}

// Five 4x3 slices 2 mm apart along z; `change` alters slice k's spec.
std::string write_series(const std::string& name, const std::function<void(int, test::DicomSliceSpec&)>& change) {
  const std::string dir = test::scratch_dir("dicom-bad-" + name);
  for (int k = 0; k < 5; ++k) {
    test::DicomSliceSpec spec;
    spec.position = glm::dvec3(-10, 5, 2.0 * k);
    spec.instance = k + 1;
    change(k, spec);
    test::write_dicom_slice(dir + "/s" + std::to_string(k) + ".dcm", spec);
  }
  return dir;
}

void expect_refused(const std::string& dir, const std::string& file, const std::string& problem) {
  const Outcome r = lamina("render " + dir + " --width 32 --height 32 --out " + dir + "/x.png");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(dir + "/" + file + ": " + problem), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/x.png"));
}

TEST(DicomCli, MalformedSeriesFailWithOneLineNamingTheFile) {
  LAMINA_REQUIRE_EXE();
  // A localizer in the series: another orientation.
  expect_refused(write_series("localizer",
                              [](int k, test::DicomSliceSpec& s) {
                                if (k == 3) s.orientation = {0, 1, 0, 0, 0, -1};
                              }),
                 "s3.dcm", "ImageOrientationPatient differs from");
  expect_refused(write_series("size",
                              [](int k, test::DicomSliceSpec& s) {
                                if (k == 2) s.columns = 5;
                              }),
                 "s2.dcm", "image size 5x3 differs from");
  expect_refused(write_series("uneven",
                              [](int k, test::DicomSliceSpec& s) {
                                if (k == 4) s.position.z = 8.7;
                              }),
                 "s4.dcm", "uneven slice spacing: gap of 2.7 mm between");
  expect_refused(write_series("missing",
                              [](int k, test::DicomSliceSpec& s) {
                                if (k >= 3) s.position.z += 4;
                              }),
                 "s3.dcm", "missing slices: gap of 6 mm between");
  expect_refused(write_series("duplicate",
                              [](int k, test::DicomSliceSpec& s) {
                                if (k == 4) s.position.z = 6;
                              }),
                 "s4.dcm", "duplicate position (-10, 5, 6)");
  expect_refused(write_series("syntax",
                              [](int k, test::DicomSliceSpec& s) {
                                if (k == 1) s.transfer_syntax_uid = "1.2.840.10008.1.2.4.100";  // MPEG-2
                              }),
                 "s1.dcm", "unsupported transfer syntax '1.2.840.10008.1.2.4.100'");
  // Only non-image objects: the folder holds no images (the message names one of them).
  const std::string objects = write_series("objects", [](int, test::DicomSliceSpec& s) { s.image = false; });
  const Outcome r = lamina("info " + objects);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(objects + ": no DICOM images (" + objects + "/s0.dcm: DICOM file without an image"),
            std::string::npos)
      << r.err;
  // One given directly is refused by name.
  const Outcome direct = lamina("info " + objects + "/s0.dcm");
  EXPECT_EQ(direct.exit_code, 1);
  EXPECT_EQ(direct.err, "lamina: " + objects + "/s0.dcm: DICOM file without an image (no Rows/Columns, modality 'CT')\n");
}

TEST(DicomCli, DamagedScannerFilesFailWithOneLine) {
  LAMINA_REQUIRE_EXE();
  // JPEG 2000 pixel data with 4 bytes overwritten: OpenJPEG's own complaints must not reach the terminal.
  LAMINA_REQUIRE_PYDICOM(j2k, "JPEG2000-embedded-sequence-delimiter.dcm");
  const Outcome r = lamina("info " + j2k);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "lamina: " + j2k + ": GDCM cannot decode the pixel data (1.2.840.10008.1.2.4.91): damaged or truncated\n");
  LAMINA_REQUIRE_PYDICOM(truncated, "rtplan_truncated.dcm");
  const Outcome t = lamina("info " + truncated);
  EXPECT_EQ(t.exit_code, 1);
  EXPECT_EQ(t.err, "lamina: " + truncated + ": damaged or truncated DICOM file (GDCM cannot parse its header)\n");
}

TEST(DicomCli, SeveralSeriesAreListedAndChosen) {
  LAMINA_REQUIRE_EXE();
  const std::string dir = write_series("two", [](int k, test::DicomSliceSpec& s) {
    if (k < 2) return;
    s.series_uid = "1.2.826.0.1.3680043.2.1125.2";
    s.series_number = "2";
    s.series_description = "second";
  });
  const Outcome refused = lamina("render " + dir + " --out " + dir + "/x.png");
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find(dir + ": 2 series, choose one with --series N or UID: 1: CT 'lamina test' 4x3, 2 images"),
            std::string::npos)
      << refused.err;
  const Outcome listed = lamina("info " + dir + " --json");
  ASSERT_EQ(listed.exit_code, 0);
  const nlohmann::json j = nlohmann::json::parse(listed.out);
  ASSERT_EQ(j["series"].size(), 2u);
  EXPECT_EQ(j["series"][1]["dims"], nlohmann::json({4, 3, 3}));
  EXPECT_FALSE(j.contains("dims"));
  const Outcome chosen = lamina("info " + dir + " --series 1.2.826.0.1.3680043.2.1125.2 --json");
  ASSERT_EQ(chosen.exit_code, 0) << chosen.err;
  EXPECT_EQ(nlohmann::json::parse(chosen.out)["dims"], nlohmann::json({4, 3, 3}));
  EXPECT_EQ(lamina("render " + dir + " --series 1 --width 32 --height 32 --out " + dir + "/one.png").exit_code, 0);
  EXPECT_EQ(lamina("info " + dir + " --series 7").exit_code, 2);
}

}  // namespace
}  // namespace lamina
