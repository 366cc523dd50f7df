// Page fills and the brick-range pass over a chunked volume (an OME-Zarr
// array zarr-python writes): the same texels and ranges as over the whole
// volume, decoding only the chunks a page overlaps (counted).
#include <gtest/gtest.h>

#include <cstdlib>

#include "lamina/paging/page_fill.h"
#include "support/test_support.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

// A 40 x 36 x 30 (x y z) u16 array in chunks of 16 x 8 x 10 (3 x 5 x 3 = 45
// chunks), blosc-compressed, or "" when zarr-python is absent.
std::string write_array(const std::string& dir) {
  const std::string path = dir + "/pages.zarr";
  const std::string script =
      "import sys\n"
      "try:\n import numpy as np, zarr\nexcept ImportError:\n sys.exit(77)\n"
      "v = (np.arange(30 * 36 * 40, dtype=np.uint64) * 2654435761 % 65521).astype('u2').reshape(30, 36, 40)\n"
      "zarr.save_array(sys.argv[1], v, chunks=(10, 8, 16))\n";
  return test::write_with_python(script, path, dir);
}

TEST(ChunkedPageFill, APageDecodesOnlyItsChunksAndGivesTheSameTexels) {
  const test::ScratchFolder scratch("chunked_pages");
  const std::string path = write_array(scratch.dir);
  if (path.empty()) GTEST_SKIP() << "zarr-python is absent (Debian python3-zarr)";
  const Volume whole = read_volume(path);
  const auto chunked = open_chunked_volume(path);
  ASSERT_EQ(chunked->chunk_count(), 45);
  // A 16^3 page at (12, 4, -2) with a border voxel reaching outside the
  // volume: clamped, it reads x [12, 27] (chunks 0-1), y [4, 19] (0-2), z [0, 13] (0-1).
  const glm::ivec3 lo(12, 4, -2), size(16);
  for (const glm::ivec3 axes : {glm::ivec3(0, 1, 2), glm::ivec3(2, 0, 1)}) {
    std::vector<uint8_t> expected(size_t(16 * 16 * 16) * texel_bytes(whole.type)), got(expected.size());
    fill_block_texels(whole, lo, size, expected.data(), axes);
    fill_block_texels(*chunked, lo, size, got.data(), axes);
    EXPECT_EQ(got, expected);
  }
  EXPECT_EQ(chunked->stats().chunks_decoded, 2 * 3 * 2);
}

TEST(ChunkedPageFill, BrickRangesDecodeEachChunkOnce) {
  const test::ScratchFolder scratch("chunked_pages");
  const std::string path = write_array(scratch.dir);
  if (path.empty()) GTEST_SKIP() << "zarr-python is absent (Debian python3-zarr)";
  const Volume whole = read_volume(path);
  ReadParams params;
  params.memory_mb = 1;  // a cache too small for a slab: nothing is decoded twice anyway
  const auto chunked = open_chunked_volume(path, params);
  const BrickGrid grid = make_brick_grid(whole.dims, whole.spacing, 8);
  const std::vector<BrickRange> expected = volume_brick_ranges(grid, whole);
  const std::vector<BrickRange> got = volume_brick_ranges(grid, *chunked);
  ASSERT_EQ(got.size(), expected.size());
  for (size_t b = 0; b < got.size(); ++b) {
    EXPECT_EQ(got[b].lo, expected[b].lo);
    EXPECT_EQ(got[b].hi, expected[b].hi);
  }
  EXPECT_EQ(chunked->stats().chunks_decoded, 45);
}

}  // namespace
}  // namespace lamina
