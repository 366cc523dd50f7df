// ReadParams::progress: reading a file reports its bytes read (for a mapped
// file, the first pass over the map), and a gzip NRRD its bytes inflated
// (from the mapped compressed bytes), from 0 to 1 without going back.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "file_writers.h"
#include "support/test_support.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

using Reports = std::map<std::string, std::vector<double>>;

ReadParams following(Reports& reports) {
  ReadParams params;
  params.progress = [&reports](std::string_view phase, double fraction) {
    reports[std::string(phase)].push_back(fraction);
  };
  return params;
}

void expect_zero_to_one(const std::vector<double>& seen, size_t at_least) {
  ASSERT_GE(seen.size(), at_least);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GT(seen[i], seen[i - 1]);
}

TEST(ReadProgress, ARawFileReportsTheBytesReadInChunks) {
  const std::string dir = test::scratch_dir("read_progress");
  // 33 MiB: three reads of at most 16 MiB.
  const std::string path = dir + "/ramp.raw";
  std::string bytes(size_t(33) << 20, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = char(i * 7);
  test::write_bytes(path, bytes);
  Reports reports;
  const RawParams raw{{1024, 1024, 33}, VoxelType::u8, glm::dvec3(1.0), false};
  const Volume v = read_volume(path, raw, following(reports));
  EXPECT_EQ(v.voxels.size(), bytes.size());
  EXPECT_TRUE(v.voxels.mapping());
  expect_zero_to_one(reports["reading"], 4);
}

TEST(ReadProgress, AGzipNrrdReportsTheBytesInflated) {
  const std::string dir = test::scratch_dir("read_progress_gzip");
  const std::string path = dir + "/ramp.nrrd";
  std::string voxels(size_t(8) << 20, '\0');
  for (size_t i = 0; i < voxels.size(); ++i) voxels[i] = char((i / 4096) * 3);
  test::write_bytes(path, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1024 1024 8\nencoding: gzip\n\n" +
                              test::gzip(voxels));
  Reports reports;
  const Volume v = read_volume(path, std::nullopt, following(reports));
  EXPECT_EQ(v.dims.z, 8);
  expect_zero_to_one(reports["decompressing"], 3);
  // Without a function nothing is reported, and the same volume is read.
  EXPECT_TRUE(read_volume(path).voxels == v.voxels);
}

}  // namespace
}  // namespace lamina
