// The chunked readers on files written by zarr-python and h5py
// (write_chunked.py): every dtype, chunks that do not divide the dims,
// missing chunks, each compressor, F order, 4D and 5D OME-Zarr with t and c,
// a 3-level pyramid, HDF5 chunked and contiguous with its attributes; every
// sample and the geometry checked; bad files are one-line errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "lamina/common/error.h"
#include "support/test_support.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

namespace fs = std::filesystem;

// The folder write_chunked.py filled (once per process), or why not.
struct Written {
  std::string dir;
  std::string skipped;
  nlohmann::json cases;
  ~Written() {
    if (!dir.empty()) fs::remove_all(dir);
  }
};

const Written& written() {
  static Written w;
  if (!w.dir.empty()) return w;
  w.dir = test::scratch_dir("chunked_writers");
  const std::string log = w.dir + "/writer.log";
  const int status = std::system(("timeout 120 /usr/bin/python3 " + test::source_dir() + "/tests/volume/write_chunked.py " +
                                  w.dir + " > " + log + " 2>&1").c_str());
  if (WIFEXITED(status) && WEXITSTATUS(status) == 77) {
    w.skipped = test::read_text(log);
  } else if (status != 0) {
    ADD_FAILURE() << "write_chunked.py failed:\n" << test::read_text(log);
    w.skipped = "the writer failed";
  } else {
    w.cases = nlohmann::json::parse(test::read_text(w.dir + "/cases.json"));
  }
  return w;
}

#define LAMINA_REQUIRE_WRITTEN(w)             \
  const Written& w = written();               \
  if (!w.skipped.empty()) GTEST_SKIP() << w.skipped

ReadParams choice(const nlohmann::json& c) {
  ReadParams params;
  params.level = c.value("level", 0);
  params.channel = c.value("channel", -1);
  params.time = c.value("time", -1);
  return params;
}

glm::dvec3 vec3(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

TEST(ChunkedReaders, EveryFileReadsVoxelExactWithItsGeometry) {
  LAMINA_REQUIRE_WRITTEN(w);
  ASSERT_GT(w.cases["reads"].size(), 40u);
  for (const nlohmann::json& c : w.cases["reads"]) {
    const std::string path = c["path"];
    SCOPED_TRACE(path + " level " + std::to_string(c["level"].get<int>()) + " channel " +
                 std::to_string(c["channel"].get<int>()) + " time " + std::to_string(c["time"].get<int>()));
    Volume v;
    try {
      v = read_volume(path, std::nullopt, choice(c));
    } catch (const Error& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    EXPECT_EQ(v.dims, glm::ivec3(c["dims"][0], c["dims"][1], c["dims"][2]));
    EXPECT_EQ(to_string(v.type), c["type"].get<std::string>());
    EXPECT_LT(glm::length(v.spacing - vec3(c["spacing"])), 1e-12);
    // Sample 0 sits at the file's translation (NGFF: pixel centres).
    EXPECT_LT(glm::length(volume_to_world(v, 0.5 * v.spacing) - vec3(c["first"])), 1e-9);
    const std::vector<double> expected = test::read_doubles(c["values"]);
    ASSERT_EQ(expected.size(), size_t(v.voxel_count()));
    size_t wrong = 0;
    for (int64_t k = 0; k < v.dims.z; ++k)
      for (int64_t j = 0; j < v.dims.y; ++j)
        for (int64_t i = 0; i < v.dims.x; ++i)
          wrong += stored_value(v, i, j, k) != expected[v.index(i, j, k)];
    EXPECT_EQ(wrong, 0u);
    // The chunk grid is the file's (a chunk larger than the volume clipped to it).
    const auto chunked = open_chunked_volume(path, choice(c));
    EXPECT_EQ(chunked->chunk_dims(), glm::min(v.dims, glm::ivec3(c["chunks"][0], c["chunks"][1], c["chunks"][2])));
  }
}

TEST(ChunkedReaders, MissingChunksAreTheFillValueAndCounted) {
  LAMINA_REQUIRE_WRITTEN(w);
  const auto chunked = open_chunked_volume(w.dir + "/missing.zarr");
  const Volume whole = read_chunked_whole(*chunked);
  const ChunkStats s = chunked->stats();
  EXPECT_EQ(s.chunks_decoded, chunked->chunk_count());  // 3 x 3 x 3 chunks, each once
  EXPECT_EQ(s.chunks_missing, 3);
  EXPECT_EQ(stored_value(whole, 0, 0, 0), -7);
}

TEST(ChunkedReaders, ARegionDecodesOnlyTheChunksItOverlaps) {
  LAMINA_REQUIRE_WRITTEN(w);
  for (const char* file : {"/codec_zstd.zarr", "/h5_int16.h5:/group/volume"}) {
    SCOPED_TRACE(file);
    const auto chunked = open_chunked_volume(w.dir + file);
    // Chunks are 6 x 4 x 5 (x y z): samples [5, 8) x [3, 5) x [4, 6) overlap
    // chunks x 0-1, y 0-1, z 0-1: 8 of the 27.
    const Volume part = chunked->read_region({5, 3, 4}, {3, 2, 2});
    EXPECT_EQ(chunked->stats().chunks_decoded, 8);
    EXPECT_GT(chunked->stats().bytes_read, 0);
    const Volume whole = read_volume(w.dir + file);
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i) EXPECT_EQ(stored_value(part, i, j, k), stored_value(whole, 5 + i, 3 + j, 4 + k));
    EXPECT_LT(glm::length(part.origin - (whole.origin + glm::dvec3(5, 3, 4) * whole.spacing)), 1e-12);
    // Read again: from the chunk cache, nothing decoded.
    chunked->read_region({5, 3, 4}, {3, 2, 2});
    EXPECT_EQ(chunked->stats().chunks_decoded, 8);
    EXPECT_EQ(chunked->stats().cache_hits, 8);
  }
}

TEST(ChunkedReaders, TheCacheStaysInsideItsBudget) {
  ChunkCache cache(1000);
  for (int n = 0; n < 10; ++n) cache.insert(n, std::make_shared<const std::vector<uint8_t>>(300, uint8_t(n)));
  EXPECT_LE(cache.held_bytes(), 1000u);
  EXPECT_NE(cache.find(9), nullptr);
  EXPECT_EQ(cache.find(0), nullptr);
}

TEST(ChunkedReaders, BadFilesAreOneLineErrorsNamingThem) {
  LAMINA_REQUIRE_WRITTEN(w);
  for (const nlohmann::json& c : w.cases["bad"]) {
    const std::string path = c["path"];
    SCOPED_TRACE(path);
    try {
      read_volume(path, std::nullopt, choice(c));
      ADD_FAILURE() << "read without an error";
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(e.kind, ErrorKind::bad_input);
      EXPECT_EQ(message.find('\n'), std::string::npos);
      EXPECT_NE(message.find(fs::path(path.substr(0, path.find(".h5:") == std::string::npos ? path.size()
                                                                                             : path.find(".h5:") + 3))
                                 .filename()
                                 .string()),
                std::string::npos)
          << message;
      EXPECT_NE(message.find(c["expect"].get<std::string>()), std::string::npos) << message;
    }
  }
}

TEST(ChunkedReaders, TheLevelChannelAndTimeAreCheckedAgainstTheData) {
  LAMINA_REQUIRE_WRITTEN(w);
  ReadParams params;
  params.channel = 3;
  EXPECT_THROW(read_volume(w.dir + "/ome_5d.zarr", std::nullopt, params), Error);
  params = {};
  params.time = 1;
  EXPECT_THROW(read_volume(w.dir + "/dtype_uint8.zarr", std::nullopt, params), Error);
  params = {};
  params.level = 1;
  EXPECT_THROW(read_volume(w.dir + "/h5_plain.h5:/a", std::nullopt, params), Error);
  EXPECT_THROW(read_volume(w.dir + "/dtype_uint8.f64", std::nullopt, params), Error);
  // Without a choice, channel 0 and time 0, with a note saying so.
  const Volume v = read_volume(w.dir + "/ome_5d.zarr");
  bool noted = false;
  for (const std::string& note : v.notes) noted |= note.find("--channel") != std::string::npos;
  EXPECT_TRUE(noted);
}

}  // namespace
}  // namespace lamina
