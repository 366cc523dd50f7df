// Readers on small files the tests write, covering what data/ does
// not: every voxel type, both byte orders, detached NRRD, NIfTI-2, qform,
// every VTI encoding and header type.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "lamina/common/error.h"
#include "support/test_support.h"
#include "volume/file_writers.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

using test::FileScalar;

const glm::ivec3 kDims{5, 4, 3};
constexpr size_t kCount = 5 * 4 * 3;

// Every sample equals the pattern value (f64 files: as f32), in order.
void expect_values(const Volume& v, FileScalar type, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(v.dims, kDims);
  const std::vector<double> expected = test::pattern(type, kCount);
  EXPECT_EQ(v.type, type == FileScalar::f64 ? VoxelType::f32 : VoxelType(int(type)));
  EXPECT_EQ(type == FileScalar::f64, !v.notes.empty());
  double lo = expected[0], hi = expected[0];
  for (size_t n = 0; n < kCount; ++n) {
    const double want = type == FileScalar::f64 ? double(float(expected[n])) : expected[n];
    lo = std::min(lo, want);
    hi = std::max(hi, want);
    const int64_t i = int64_t(n % 5), j = int64_t(n / 5 % 4), k = int64_t(n / 20);
    ASSERT_EQ(stored_value(v, i, j, k), want) << "sample " << n;
  }
  EXPECT_EQ(v.stored_range.min, lo);
  EXPECT_EQ(v.stored_range.max, hi);
}

std::string nrrd_header(FileScalar type, bool big_endian, const std::string& encoding, const std::string& extra = "") {
  return std::string("NRRD0004\n# written by the lamina tests\ntype: ") + test::nrrd_name(type) +
         "\ndimension: 3\nsizes: 5 4 3\nspacings: 0.5 1 2\nendian: " + (big_endian ? "big" : "little") +
         "\nencoding: " + encoding + "\n" + extra;
}

TEST(NrrdReader, EveryTypeBothEndiansRawAndGzip) {
  const std::string dir = test::scratch_dir("nrrd_types");
  for (FileScalar type : test::kAllScalars)
    for (bool big : {false, true})
      for (bool gz : {false, true}) {
        const std::string data = test::encode(test::pattern(type, kCount), type, big);
        const std::string path = dir + "/" + test::scalar_label(type) + (big ? "_be" : "_le") + (gz ? "_gz" : "") + ".nrrd";
        test::write_bytes(path, nrrd_header(type, big, gz ? "gzip" : "raw") + "\n" + (gz ? test::gzip(data) : data));
        const Volume v = read_volume(path);
        expect_values(v, type, path);
        EXPECT_EQ(v.spacing, glm::dvec3(0.5, 1, 2));
        EXPECT_EQ(v.origin, glm::dvec3(-0.25, -0.5, -1));
        EXPECT_EQ(v.source, path);
      }
}

TEST(NrrdReader, DetachedHeaderRawAndGzip) {
  const std::string dir = test::scratch_dir("nrrd_detached");
  std::filesystem::create_directories(dir + "/data");
  const std::string data = test::encode(test::pattern(FileScalar::i16, kCount), FileScalar::i16, true);
  test::write_bytes(dir + "/data/vol.raw", std::string(7, 'x') + data);
  test::write_bytes(dir + "/raw.nhdr", nrrd_header(FileScalar::i16, true, "raw", "byte skip: 7\ndata file: data/vol.raw\n"));
  expect_values(read_volume(dir + "/raw.nhdr"), FileScalar::i16, "raw.nhdr");
  test::write_bytes(dir + "/data/vol.raw.gz", test::gzip(data));
  test::write_bytes(dir + "/gz.nhdr", nrrd_header(FileScalar::i16, true, "gz", "datafile: ./data/vol.raw.gz\n"));
  expect_values(read_volume(dir + "/gz.nhdr"), FileScalar::i16, "gz.nhdr");
  // byte skip -1: the data is the file's last bytes.
  test::write_bytes(dir + "/tail.nhdr", nrrd_header(FileScalar::i16, true, "raw", "byte skip: -1\ndata file: data/vol.raw\n"));
  expect_values(read_volume(dir + "/tail.nhdr"), FileScalar::i16, "tail.nhdr");
}

TEST(NrrdReader, SpaceDirectionsAndOrigin) {
  const std::string dir = test::scratch_dir("nrrd_space");
  const std::string data = test::encode(test::pattern(FileScalar::u8, kCount), FileScalar::u8, false);
  // Axis i steps 2 along +y, j steps 3 along -x, k steps 0.5 along +z.
  test::write_bytes(dir + "/rot.nrrd", "NRRD0005\ntype: uint8\ndimension: 3\nspace: right-anterior-superior\n"
                                       "sizes: 5 4 3\nspace directions: (0,2,0) (-3,0,0) (0,0,0.5)\n"
                                       "space origin: (10,20,30)\nkinds: domain domain domain\nencoding: raw\n"
                                       "key:=value\n\n" + data);
  const Volume v = read_volume(dir + "/rot.nrrd");
  expect_values(v, FileScalar::u8, "rot.nrrd");
  EXPECT_EQ(v.spacing, glm::dvec3(2, 3, 0.5));
  EXPECT_EQ(v.direction[0], glm::dvec3(0, 1, 0));
  EXPECT_EQ(v.direction[1], glm::dvec3(-1, 0, 0));
  EXPECT_EQ(v.direction[2], glm::dvec3(0, 0, 1));
  // Box corner = (10, 20, 30) - D (spacing / 2) = (10 + 1.5, 20 - 1, 30 - 0.25).
  EXPECT_NEAR(v.origin.x, 11.5, 1e-12);
  EXPECT_NEAR(v.origin.y, 19, 1e-12);
  EXPECT_NEAR(v.origin.z, 29.75, 1e-12);
}

test::NiftiFields nifti_fields(int version, FileScalar type, bool big) {
  test::NiftiFields f;
  f.version = version;
  f.big_endian = big;
  f.dims = kDims;
  f.datatype = test::nifti_code(type);
  f.bitpix = int(8 * test::scalar_size(type));
  f.pixdim[1] = 0.5;
  f.pixdim[2] = 1;
  f.pixdim[3] = 2;
  return f;
}

TEST(NiftiReader, EveryTypeBothEndiansBothVersionsPlainAndGzip) {
  const std::string dir = test::scratch_dir("nifti_types");
  for (int version : {1, 2})
    for (FileScalar type : test::kAllScalars)
      for (bool big : {false, true})
        for (bool gz : {false, true}) {
          const std::string file = test::nifti_file(nifti_fields(version, type, big),
                                                    test::encode(test::pattern(type, kCount), type, big));
          const std::string path = dir + "/v" + std::to_string(version) + "_" + test::scalar_label(type) +
                                   (big ? "_be" : "_le") + (gz ? ".nii.gz" : ".nii");
          test::write_bytes(path, gz ? test::gzip(file) : file);
          const Volume v = read_volume(path);
          expect_values(v, type, path);
          EXPECT_EQ(v.spacing, glm::dvec3(0.5, 1, 2));
          EXPECT_EQ(v.rescale_slope, 1.0);  // scl_slope 0: no rescale
          EXPECT_EQ(v.origin, glm::dvec3(-0.25, -0.5, -1));
        }
}

TEST(NiftiReader, QformOnly) {
  const std::string dir = test::scratch_dir("nifti_qform");
  for (int version : {1, 2}) {
    test::NiftiFields f = nifti_fields(version, FileScalar::u8, false);
    f.qform_code = 1;
    f.pixdim[0] = -1;  // qfac: the k axis flips
    // 90 degrees about +z: (b, c, d) = (0, 0, sin 45): i -> +y, j -> -x.
    f.quatern[2] = std::sin(std::numbers::pi / 4);
    f.qoffset[0] = 7;
    f.qoffset[1] = 8;
    f.qoffset[2] = 9;
    const std::string path = dir + "/q" + std::to_string(version) + ".nii";
    test::write_bytes(path, test::nifti_file(f, test::encode(test::pattern(FileScalar::u8, kCount), FileScalar::u8, false)));
    const Volume v = read_volume(path);
    expect_values(v, FileScalar::u8, path);
    EXPECT_NEAR(v.spacing.x, 0.5, 1e-6);
    EXPECT_NEAR(v.spacing.z, 2, 1e-6);
    const glm::dvec3 want[3] = {{0, 1, 0}, {-1, 0, 0}, {0, 0, -1}};
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(glm::length(v.direction[c] - want[c]), 0, 1e-6) << "column " << c;
    // Corner = (7, 8, 9) - (0, 0.25, 0) - (-0.5, 0, 0) - (0, 0, -1).
    EXPECT_NEAR(glm::length(v.origin - glm::dvec3(7.5, 7.75, 10)), 0, 1e-6);
    EXPECT_TRUE(v.notes.empty());
  }
}

TEST(NiftiReader, SformWinsRescaleAndShear) {
  const std::string dir = test::scratch_dir("nifti_sform");
  test::NiftiFields f = nifti_fields(1, FileScalar::i16, false);
  f.qform_code = 1;  // ignored: sform_code > 0 wins
  f.quatern[0] = 1;
  f.sform_code = 2;
  f.srow[0][0] = 0.5;
  f.srow[1][1] = 1;
  f.srow[2][2] = 2;
  f.srow[0][3] = -10;
  f.srow[1][3] = 20;
  f.srow[2][3] = 30;
  f.scl_slope = 0.25;
  f.scl_inter = -100;
  const std::string voxels = test::encode(test::pattern(FileScalar::i16, kCount), FileScalar::i16, false);
  test::write_bytes(dir + "/s.nii", test::nifti_file(f, voxels));
  const Volume v = read_volume(dir + "/s.nii");
  expect_values(v, FileScalar::i16, "s.nii");
  EXPECT_EQ(v.direction, glm::dmat3(1.0));
  EXPECT_EQ(v.origin, glm::dvec3(-10.25, 19.5, 29));
  EXPECT_EQ(v.rescale_slope, 0.25);
  EXPECT_EQ(v.rescale_intercept, -100);
  EXPECT_EQ(data_value(v, 1, 0, 0), 0.25 * test::pattern(FileScalar::i16, 2)[1] - 100);

  // A sheared sform: j's column leans toward x. Spacing is the column norms,
  // the direction is orthonormalised, and a note says so.
  f.srow[0][1] = 1;
  test::write_bytes(dir + "/shear.nii", test::nifti_file(f, voxels));
  const Volume s = read_volume(dir + "/shear.nii");
  EXPECT_NEAR(s.spacing.y, std::sqrt(2.0), 1e-6);
  EXPECT_EQ(s.notes.size(), 1u);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(glm::dot(s.direction[a], s.direction[b]), a == b ? 1 : 0, 1e-9);
  EXPECT_NEAR(glm::length(s.direction[1] - glm::dvec3(0, 1, 0)), 0, 1e-9);
}

// A VTI file around one DataArray.
struct VtiCase {
  std::string format;  // ascii, binary, appended
  bool compressed = false;
  bool uint64_header = false;
  bool big_endian = false;
  bool appended_base64 = false;
  size_t block_size = 1 << 15;
};

std::string vti_file(const VtiCase& c, FileScalar type, const std::vector<double>& values,
                     const std::string& image_attributes = "WholeExtent=\"0 4 0 3 0 2\" Origin=\"0 0 0\" Spacing=\"0.5 1 2\"") {
  std::string root = std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"") +
                     (c.big_endian ? "BigEndian" : "LittleEndian") + "\" header_type=\"" +
                     (c.uint64_header ? "UInt64" : "UInt32") + "\"" +
                     (c.compressed ? " compressor=\"vtkZLibDataCompressor\"" : "") + ">\n";
  std::string body, appended;
  const std::string payload = test::vti_binary(test::encode(values, type, c.big_endian), c.compressed,
                                               c.uint64_header, c.big_endian, c.block_size);
  if (c.format == "ascii") {
    for (double v : values) body += std::to_string(v) + " ";
  } else if (c.format == "binary") {
    // VTK encodes the header words and the compressed data separately.
    const size_t word = c.uint64_header ? 8 : 4;
    const size_t header = c.compressed ? (3 + (values.size() * test::scalar_size(type) + c.block_size - 1) / c.block_size) * word : 0;
    body = test::base64(payload.substr(0, header)) + test::base64(payload.substr(header));
  } else {
    appended = c.appended_base64 ? test::base64(payload) : payload;
  }
  std::string array = std::string("<DataArray type=\"") + test::vtk_name(type) + "\" Name=\"density\" format=\"" +
                      c.format + "\"" + (c.format == "appended" ? " offset=\"0\"" : "") + ">\n" + body + "\n</DataArray>\n";
  std::string file = root + "<ImageData " + image_attributes + ">\n<Piece>\n<PointData Scalars=\"density\">\n" +
                     "<DataArray type=\"Float32\" Name=\"other\" format=\"ascii\">1 2</DataArray>\n" + array +
                     "</PointData>\n</Piece>\n</ImageData>\n";
  if (c.format == "appended")
    file += std::string("<AppendedData encoding=\"") + (c.appended_base64 ? "base64" : "raw") + "\">\n   _" + appended +
            "\n</AppendedData>\n";
  return file + "</VTKFile>\n";
}

TEST(VtiReader, EveryFormatHeaderAndCompression) {
  const std::string dir = test::scratch_dir("vti_formats");
  std::vector<VtiCase> cases = {{"ascii"}};
  for (const std::string format : {"binary", "appended"})
    for (bool compressed : {false, true})
      for (bool u64 : {false, true})
        for (bool base64 : {false, true}) {
          if (format == "binary" && base64) continue;
          cases.push_back({format, compressed, u64, false, base64});
        }
  cases.push_back({"appended", true, false, true, false});           // big-endian data and headers
  cases.push_back({"binary", true, true, true, false});
  cases.push_back({"appended", true, true, false, false, 64});       // several zlib blocks, a partial last one
  cases.push_back({"binary", true, false, false, false, 32});
  for (const VtiCase& c : cases)
    for (FileScalar type : {FileScalar::i16, FileScalar::f32}) {
      const std::string path = dir + "/" + c.format + (c.compressed ? "_z" : "") + (c.uint64_header ? "_u64" : "_u32") +
                               (c.big_endian ? "_be" : "") + (c.appended_base64 ? "_b64" : "") + "_" +
                               std::to_string(c.block_size) + "_" + test::scalar_label(type) + ".vti";
      test::write_bytes(path, vti_file(c, type, test::pattern(type, kCount)));
      const Volume v = read_volume(path);
      if (c.format == "ascii" && type == FileScalar::f32) {
        // std::to_string keeps 6 decimals: compare to that precision.
        const std::vector<double> want = test::pattern(type, kCount);
        for (size_t n = 0; n < kCount; ++n) ASSERT_NEAR(stored_value(v, n % 5, n / 5 % 4, n / 20), want[n], 1e-3);
        continue;
      }
      expect_values(v, type, path);
      EXPECT_EQ(v.spacing, glm::dvec3(0.5, 1, 2));
      EXPECT_EQ(v.origin, glm::dvec3(-0.25, -0.5, -1));
      // Uncompressed appended voxels in native order are used where they lie:
      // raw ones in the mapping, base64 ones in the decoded bytes (no second copy).
      if (c.format == "appended" && !c.compressed && !c.big_endian) EXPECT_TRUE(v.voxels.is_view()) << path;
    }
}

TEST(VtiReader, EveryType) {
  const std::string dir = test::scratch_dir("vti_types");
  for (FileScalar type : test::kAllScalars)
    for (bool big : {false, true}) {
      const std::string path = dir + "/" + test::scalar_label(type) + (big ? "_be" : "_le") + ".vti";
      test::write_bytes(path, vti_file({"appended", true, true, big, false, 100}, type, test::pattern(type, kCount)));
      expect_values(read_volume(path), type, path);
    }
}

TEST(VtiReader, DirectionOriginAndExtentStart) {
  const std::string dir = test::scratch_dir("vti_direction");
  // Direction row-major: rows (0 -1 0), (1 0 0), (0 0 1): i -> +y, j -> -x.
  const std::string path = dir + "/d.vti";
  test::write_bytes(path, vti_file({"binary"}, FileScalar::u8, test::pattern(FileScalar::u8, kCount),
                                   "WholeExtent=\"2 6 0 3 -1 1\" Origin=\"10 20 30\" Spacing=\"0.5 1 2\" "
                                   "Direction=\"0 -1 0 1 0 0 0 0 1\""));
  const Volume v = read_volume(path);
  expect_values(v, FileScalar::u8, path);
  EXPECT_EQ(v.direction[0], glm::dvec3(0, 1, 0));
  EXPECT_EQ(v.direction[1], glm::dvec3(-1, 0, 0));
  // Sample 0 is extent index (2, 0, -1): Origin + D (1, 0, -2) = (10, 21, 28); the corner is half a voxel before.
  const glm::dvec3 first = v.origin + v.direction * (0.5 * v.spacing);
  EXPECT_NEAR(glm::length(first - glm::dvec3(10, 21, 28)), 0, 1e-12);
}

TEST(RawReader, EveryTypeAndSizeMismatch) {
  const std::string dir = test::scratch_dir("raw");
  for (FileScalar type : test::kAllScalars) {
    if (type == FileScalar::f64) continue;  // raw has lamina's types only
    for (bool big : {false, true}) {
      const std::string path = dir + "/" + test::scalar_label(type) + (big ? "_be" : "_le") + ".bin";
      test::write_bytes(path, test::encode(test::pattern(type, kCount), type, big));
      const RawParams params{kDims, VoxelType(int(type)), {0.5, 1, 2}, big};
      const Volume v = read_volume(path, params);
      expect_values(v, type, path);
      EXPECT_EQ(v.spacing, glm::dvec3(0.5, 1, 2));
    }
  }
  const std::string bytes = test::encode(test::pattern(FileScalar::u16, kCount), FileScalar::u16, false);
  for (const std::string& wrong : {bytes.substr(1), bytes + "x"}) {
    test::write_bytes(dir + "/wrong.raw", wrong);
    try {
      read_volume(dir + "/wrong.raw", RawParams{kDims, VoxelType::u16});
      FAIL() << "accepted " << wrong.size() << " bytes";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind, ErrorKind::bad_input);
      const std::string m = e.what();
      EXPECT_NE(m.find(wrong.size() < bytes.size() ? "too short" : "too long"), std::string::npos) << m;
    }
  }
}

TEST(Readers, InMemoryMaxBytesAndDispatch) {
  const std::string data = test::encode(test::pattern(FileScalar::u16, kCount), FileScalar::u16, false);
  const std::string file = nrrd_header(FileScalar::u16, false, "raw") + "\n" + data;
  EXPECT_EQ(read_nrrd_memory(file, "mem.nrrd").dims, kDims);
  ReadParams tight;
  tight.max_bytes = kCount * 2 - 1;
  EXPECT_THROW(read_nrrd_memory(file, "mem.nrrd", tight), Error);
  tight.max_bytes = kCount * 2;
  EXPECT_EQ(read_nrrd_memory(file, "mem.nrrd", tight).dims, kDims);
  ReadParams no_files;
  no_files.allow_data_files = false;
  EXPECT_THROW(read_nrrd_memory(nrrd_header(FileScalar::u16, false, "raw", "data file: x.raw\n"), "mem.nhdr", no_files),
               Error);
  try {
    read_volume("volume.xyz");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("volume.xyz: ", 0), 0u);
  }
  try {
    read_volume("/nonexistent/dir/head.nrrd");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::bad_input);
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/head.nrrd: no such file");
  }
}

}  // namespace
}  // namespace lamina
