// A chunked volume left in its chunks is decoded once in full, not twice:
// opened without a pass, its first stored range is an estimate (the omero
// window, else the pyramid's coarsest level), and the one pass that finds the
// brick ranges gives the exact range too (counted in chunk decodes).
#include <gtest/gtest.h>

#include "lamina/paging/page_fill.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/zarr.h"
#include "support/test_support.h"

namespace lamina {
namespace {

// 3 levels of a 96 x 64 x 48 (x y z) u8 volume (values 7 to 251) in chunks of
// 16^3 (72 chunks at level 0), the lower levels strided; `omero` the .zattrs
// "omero" value as Python ("" for none). "" when zarr-python is absent.
std::string write_pyramid(const std::string& dir, const std::string& omero) {
  const std::string script =
      "import sys\n"
      "try:\n import numpy as np, zarr\nexcept ImportError:\n sys.exit(77)\n"
      "z, y, x = np.meshgrid(np.arange(48), np.arange(64), np.arange(96), indexing='ij')\n"
      "v = (7 + (x * 3 + y * 5 + z * 11) % 245).astype('u1')\n"
      "g = zarr.open_group(sys.argv[1], mode='w')\n"
      "for n in range(3):\n g.create_dataset(str(n), data=v[::2**n, ::2**n, ::2**n], chunks=(16, 16, 16))\n"
      "g.attrs['multiscales'] = [{'version': '0.4', 'axes': [{'name': a, 'type': 'space'} for a in 'zyx'], "
      "'datasets': [{'path': str(n), 'coordinateTransformations': [{'type': 'scale', 'scale': [2**n] * 3}]} "
      "for n in range(3)]}]\n" +
      (omero.empty() ? std::string() : "g.attrs['omero'] = " + omero + "\n");
  return test::write_with_python(script, dir + "/pass.zarr", dir);
}

// In its chunks, opened without a pass, with a chunk cache (128 KiB) smaller
// than the 72 chunks (288 KiB): a second pass would decode them again.
ReadParams opened_without_a_pass() {
  ReadParams read;
  read.chunked_reading = ReadParams::ChunkedReading::in_place;
  read.find_stored_range = false;
  read.memory_mb = 1;
  return read;
}

TEST(ChunkedPass, OnePassGivesTheExactRangeAndTheBrickRanges) {
  const test::ScratchFolder scratch("chunked_pass");
  const std::string path = write_pyramid(scratch.dir, "");
  if (path.empty()) GTEST_SKIP() << "zarr-python is absent (Debian python3-zarr)";
  Volume fine = read_volume(path, std::nullopt, opened_without_a_pass());
  ASSERT_TRUE(fine.chunks);
  ASSERT_EQ(fine.chunks->chunk_count(), 72);
  // The first range: level 2's (read whole, its own chunks), no full-resolution chunk decoded.
  EXPECT_TRUE(fine.stored_range_estimated);
  EXPECT_EQ(fine.chunks->stats().chunks_decoded, 0);
  ReadParams coarsest;
  coarsest.level = 2;
  const Volume level2 = read_volume(path, std::nullopt, coarsest);
  EXPECT_EQ(fine.stored_range.min, level2.stored_range.min);
  EXPECT_EQ(fine.stored_range.max, level2.stored_range.max);

  // The one pass: the exact range, then the renderer's brick ranges with no decode more.
  const BrickGrid grid = make_brick_grid(fine.dims, fine.spacing, 8);
  finish_stored_range(fine, grid);
  EXPECT_FALSE(fine.stored_range_estimated);
  const std::vector<BrickRange> ranges = volume_brick_ranges(grid, fine);
  EXPECT_EQ(fine.chunks->stats().chunks_decoded, 72);
  const Volume whole = read_volume(path);
  EXPECT_EQ(fine.stored_range.min, 7);
  EXPECT_EQ(fine.stored_range.min, whole.stored_range.min);
  EXPECT_EQ(fine.stored_range.max, whole.stored_range.max);
  const std::vector<BrickRange> expected = volume_brick_ranges(grid, whole);
  ASSERT_EQ(ranges.size(), expected.size());
  for (size_t i = 0; i < ranges.size(); ++i) {
    EXPECT_EQ(ranges[i].lo, expected[i].lo) << "brick " << i;
    EXPECT_EQ(ranges[i].hi, expected[i].hi) << "brick " << i;
  }
  // Another brick size is another pass.
  volume_brick_ranges(make_brick_grid(fine.dims, fine.spacing, 16), fine);
  EXPECT_GT(fine.chunks->stats().chunks_decoded, 72 + 36);
}

TEST(ChunkedPass, TheOmeroWindowIsTheFirstRange) {
  const test::ScratchFolder scratch("chunked_pass");
  const std::string path =
      write_pyramid(scratch.dir, "{'channels': [{'window': {'min': 0, 'max': 255, 'start': 20, 'end': 200}}]}");
  if (path.empty()) GTEST_SKIP() << "zarr-python is absent (Debian python3-zarr)";
  Volume fine = read_volume(path, std::nullopt, opened_without_a_pass());
  EXPECT_TRUE(fine.stored_range_estimated);
  EXPECT_EQ(fine.stored_range.min, 0);
  EXPECT_EQ(fine.stored_range.max, 255);
  EXPECT_EQ(fine.chunks->stats().chunks_decoded, 0);
  finish_stored_range(fine, make_brick_grid(fine.dims, fine.spacing, 8));
  EXPECT_EQ(fine.stored_range.min, 7);
  EXPECT_EQ(fine.stored_range.max, 251);
  // Read with its pass (the library's default), the range is exact at once.
  ReadParams exact = opened_without_a_pass();
  exact.find_stored_range = true;
  const Volume opened = read_volume(path, std::nullopt, exact);
  EXPECT_FALSE(opened.stored_range_estimated);
  EXPECT_EQ(opened.stored_range.max, 251);
}

TEST(ChunkedPass, OmeroWindowsAreReadOrLeftUnknownNeverAnError) {
  const auto windows = [](const std::string& omero) {
    return detail::parse_ome_multiscale(
               R"({"multiscales": [{"axes": ["z", "y", "x"], "datasets": [{"path": "0"}]}], "omero": )" + omero + "}",
               "test.zattrs")
        .windows;
  };
  const auto w = windows(R"({"channels": [{"window": {"start": 10, "end": 90}},
                                          {"window": {"min": "a", "max": 2}}, {"label": "x"},
                                          {"window": {"min": 5, "max": 1, "start": 1, "end": 2}}]})");
  ASSERT_EQ(w.size(), 4u);
  EXPECT_TRUE(w[0].known);
  EXPECT_EQ(w[0].lo, 10);
  EXPECT_EQ(w[0].hi, 90);
  EXPECT_EQ(w[0].from, "start/end");
  EXPECT_FALSE(w[1].known);
  EXPECT_FALSE(w[2].known);
  EXPECT_TRUE(w[3].known);  // min > max: the display window instead
  EXPECT_EQ(w[3].from, "start/end");
  EXPECT_TRUE(windows(R"("not an object")").empty());
  EXPECT_TRUE(windows(R"({"channels": 3})").empty());
}

}  // namespace
}  // namespace lamina
