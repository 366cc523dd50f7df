// Readers on files written by the formats' own tools (write_with_real_writers.py):
// VTK 9's vtkXMLImageDataWriter, vtkXMLPImageDataWriter and
// vtkStructuredPointsWriter (python3-vtk9), and teem's unu (teem-apps).
// Every sample and the geometry are checked against the arrays written.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "lamina/common/error.h"
#include "support/test_support.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

namespace fs = std::filesystem;

// The folder the writer filled, or the reason it could not ("" on success).
struct Written {
  std::string dir;
  std::string skipped;
};

// Runs the writer once per process for each tool.
const Written& written(const std::string& tool) {
  static std::map<std::string, Written> cache;
  auto [it, fresh] = cache.try_emplace(tool);
  if (!fresh) return it->second;
  Written& w = it->second;
  w.dir = test::scratch_dir("real_" + tool);
  if (!fs::exists("/usr/bin/python3")) {
    w.skipped = "/usr/bin/python3 is absent";
    return w;
  }
  const std::string log = w.dir + "/writer.log";
  const std::string command = "/usr/bin/python3 " + test::source_dir() + "/tests/volume/write_with_real_writers.py " +
                              tool + " " + w.dir + " > " + log + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  if (WIFEXITED(status) && WEXITSTATUS(status) == 77) {
    w.skipped = text.str();
  } else if (status != 0) {
    ADD_FAILURE() << command << " failed:\n" << text.str();
    w.skipped = "the writer failed";
  }
  return w;
}

glm::dvec3 vec3(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

std::vector<double> read_doubles(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<double> values;
  double v;
  while (in.read(reinterpret_cast<char*>(&v), sizeof v)) values.push_back(v);
  return values;
}

// One read of a written file against what was written.
void check_case(const std::string& dir, const nlohmann::json& c) {
  {
    const std::string file = c["file"];
    const std::string path = dir + "/" + file;
    SCOPED_TRACE(file + " array '" + c["array"].get<std::string>() + "' component " + std::to_string(c["component"].get<int>()));
    ReadParams params;
    params.array = c["array"];
    params.component = c["component"];
    Volume v;
    try {
      v = read_volume(path, std::nullopt, params);
    } catch (const Error& e) {
      FAIL() << e.what();
    }
    const glm::ivec3 dims(c["dims"][0].get<int>(), c["dims"][1].get<int>(), c["dims"][2].get<int>());
    ASSERT_EQ(v.dims, dims);
    EXPECT_EQ(std::string(to_string(v.type)), c["type"].get<std::string>());
    const glm::dvec3 spacing = vec3(c["spacing"]);
    EXPECT_LT(glm::length(v.spacing - spacing), 1e-12 * glm::length(spacing));
    for (int a = 0; a < 3; ++a) EXPECT_LT(glm::length(v.direction[a] - vec3(c["direction"][a])), 1e-12) << "axis " << a;
    // The world position of sample (0, 0, 0): half a voxel inside the box corner.
    const glm::dvec3 first = v.origin + v.direction * (0.5 * v.spacing);
    EXPECT_LT(glm::length(first - vec3(c["first"])), 1e-9) << first.x << " " << first.y << " " << first.z;
    const std::vector<double> expected = read_doubles(dir + "/" + c["values"].get<std::string>());
    ASSERT_EQ(expected.size(), size_t(v.voxel_count()));
    const double tolerance = c["tolerance"];
    for (int64_t n = 0; n < v.voxel_count(); ++n) {
      const int64_t i = n % dims.x, j = n / dims.x % dims.y, k = n / (int64_t(dims.x) * dims.y);
      const double got = stored_value(v, i, j, k), want = expected[size_t(n)];
      if (tolerance == 0)
        ASSERT_EQ(got, want) << "sample " << i << " " << j << " " << k;
      else
        ASSERT_NEAR(got, want, tolerance * std::max(1.0, std::abs(want))) << "sample " << i << " " << j << " " << k;
    }
    const std::string extension = fs::path(file).extension().string();
    if (extension == ".vti" || extension == ".pvti" || extension == ".vtk") {
      EXPECT_FALSE(v.arrays.empty());
    }
  }
}

// Checks every case of `cases.json` whose file has one of `extensions`; returns how many.
size_t check_cases(const std::string& dir, const std::set<std::string>& extensions) {
  std::ifstream in(dir + "/cases.json");
  const nlohmann::json cases = nlohmann::json::parse(in);
  size_t checked = 0;
  for (const nlohmann::json& c : cases) {
    if (!extensions.count(fs::path(c["file"].get<std::string>()).extension().string())) continue;
    check_case(dir, c);
    ++checked;
  }
  return checked;
}

TEST(RealWriters, VtkXmlImageDataEveryTypeCompressorModeAndHeader) {
  const Written& w = written("vtk");
  if (!w.skipped.empty()) GTEST_SKIP() << "VTK writers unavailable, skipping: " << w.skipped;
  // 8 types x (3 compressed + 1 plain) x 3 binary modes x 2 header types + 8 ascii, 4 reads each.
  EXPECT_EQ(check_cases(w.dir, {".vti"}), size_t(8 * (4 * 3 * 2 + 1) * 4));
}

TEST(RealWriters, VtkParallelImageDataPieces) {
  const Written& w = written("vtk");
  if (!w.skipped.empty()) GTEST_SKIP() << "VTK writers unavailable, skipping: " << w.skipped;
  EXPECT_EQ(check_cases(w.dir, {".pvti"}), size_t(4 * (4 * 2 + 1) * 2 * 4));
}

TEST(RealWriters, VtkLegacyStructuredPoints) {
  const Written& w = written("vtk");
  if (!w.skipped.empty()) GTEST_SKIP() << "VTK writers unavailable, skipping: " << w.skipped;
  // 8 types x 2 modes x 2 versions, 4 reads each except ASCII floats (scalars only).
  EXPECT_EQ(check_cases(w.dir, {".vtk"}), size_t(6 * 2 * 2 * 4 + 2 * 2 * 4 + 2 * 2));
}

// A rank asking for a region inside one piece reads that piece only, and
// gets the samples and placement the whole volume has there.
TEST(RealWriters, PvtiRegionReadsOnlyTheOverlappingPieces) {
  const Written& w = written("vtk");
  if (!w.skipped.empty()) GTEST_SKIP() << "VTK writers unavailable, skipping: " << w.skipped;
  size_t regions = 0;
  // Without ghost layers, so that a piece's inside is no other piece's.
  for (const std::string name : {"p_int16_zlib_appended_g0.pvti", "p_float32_lz4_binary_g0.pvti"}) {
    SCOPED_TRACE(name);
    const std::string path = w.dir + "/" + name;
    const Volume whole = read_volume(path);
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    const PvtiLayout layout = read_pvti_layout(text.str(), path);
    ASSERT_GE(layout.pieces.size(), 3u);
    for (const PvtiPiece& piece : layout.pieces) {
      // The piece's box less the layers it shares with its neighbours.
      glm::ivec3 first = piece.first, dims = piece.dims;
      for (int a = 0; a < 3; ++a)
        if (piece.dims[a] < layout.dims[a] && dims[a] > 2) {
          first[a] += 1;
          dims[a] -= 2;
        }
      std::set<std::string> expected_reads;
      for (const PvtiPiece& other : layout.pieces) {
        bool overlaps = true;
        for (int a = 0; a < 3; ++a)
          overlaps &= other.first[a] < first[a] + dims[a] && first[a] < other.first[a] + other.dims[a];
        if (overlaps) expected_reads.insert(other.path);
      }
      std::set<std::string> reads;
      const Volume region = read_pvti_region(layout, first, dims, {}, [&](const std::string& p) {
        reads.insert(p);
        std::ifstream f(p, std::ios::binary);
        std::stringstream s;
        s << f.rdbuf();
        return s.str();
      });
      EXPECT_EQ(reads, expected_reads);
      EXPECT_LT(reads.size(), layout.pieces.size());
      ASSERT_EQ(region.dims, dims);
      const glm::dvec3 at = volume_to_world(whole, (glm::dvec3(first) + 0.5) * whole.spacing);
      EXPECT_LT(glm::length(volume_to_world(region, 0.5 * region.spacing) - at), 1e-9);
      for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
          for (int i = 0; i < dims.x; ++i)
            ASSERT_EQ(stored_value(region, i, j, k), stored_value(whole, first.x + i, first.y + j, first.z + k));
      ++regions;
    }
  }
  EXPECT_GE(regions, 6u);
}

TEST(RealWriters, TeemNrrdEveryTypeEncodingAndDetachedData) {
  const Written& w = written("teem");
  if (!w.skipped.empty()) GTEST_SKIP() << "teem's unu unavailable, skipping: " << w.skipped;
  // 8 types x 5 encodings + 3 x 4 big-endian; 2 types x list/pattern x raw/gzip x 3 sub-dimensions.
  EXPECT_EQ(check_cases(w.dir, {".nrrd", ".nhdr"}), size_t(8 * 5 + 3 * 4 + 2 * 2 * 2 * 3));
  // unu save -f vtk: teem's legacy VTK writer.
  EXPECT_EQ(check_cases(w.dir, {".vtk"}), 1u);
}

}  // namespace
}  // namespace lamina
