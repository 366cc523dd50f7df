// The file's pyramid used: an OME-Zarr with lower levels (zarr-python, each
// level the 2x2x2 mean of the one above) gives the viewer's coarse level and a
// far view's level by reading that level (counted), not by building one from
// the full resolution; and its samples agree with the built coarse level.
#include <gtest/gtest.h>

#include <cmath>

#include "lamina/paging/coarse_level.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/volume/readers.h"
#include "support/test_support.h"

namespace lamina {
namespace {

// 3 levels of a 64 x 48 x 40 (x y z) u8 blob in chunks of 16^3: 36, 8 and 1
// chunks; spacing 0.5, 1, 2. "" when zarr-python is absent.
std::string write_pyramid(const std::string& dir) {
  const std::string script =
      "import sys\n"
      "try:\n import numpy as np, zarr\nexcept ImportError:\n sys.exit(77)\n"
      "z, y, x = np.meshgrid(np.linspace(-1, 1, 40), np.linspace(-1, 1, 48), np.linspace(-1, 1, 64), indexing='ij')\n"
      "v = np.clip(220 * np.exp(-4 * (x * x + y * y + z * z)) + 30 * (x + 1), 0, 255).astype('u1')\n"
      "g = zarr.open_group(sys.argv[1], mode='w')\n"
      "levels = [v]\n"
      "for n in range(2):\n"
      " a = levels[-1].astype('f8')\n"
      " levels.append(np.round((a[0::2, 0::2, 0::2] + a[1::2, 0::2, 0::2] + a[0::2, 1::2, 0::2] + a[0::2, 0::2, 1::2]"
      " + a[1::2, 1::2, 0::2] + a[1::2, 0::2, 1::2] + a[0::2, 1::2, 1::2] + a[1::2, 1::2, 1::2]) / 8).astype('u1'))\n"
      "for n, l in enumerate(levels):\n g.create_dataset(str(n), data=l, chunks=(16, 16, 16))\n"
      "g.attrs['multiscales'] = [{'version': '0.4', 'axes': [{'name': a, 'type': 'space'} for a in 'zyx'], "
      "'datasets': [{'path': str(n), 'coordinateTransformations': [{'type': 'scale', 'scale': [0.5 * 2**n] * 3}]} "
      "for n in range(3)]}]\n";
  return test::write_with_python(script, dir + "/pyramid.zarr", dir);
}

TEST(PyramidLevel, TheCoarseLevelIsReadFromTheFilesLowerLevel) {
  const test::ScratchFolder scratch("pyramid_level");
  const std::string path = write_pyramid(scratch.dir);
  if (path.empty()) GTEST_SKIP() << "zarr-python is absent (Debian python3-zarr)";
  EXPECT_EQ(pyramid_levels(path), 3);
  ReadParams read;
  read.chunked_reading = ReadParams::ChunkedReading::in_place;
  const Volume fine = read_volume(path, std::nullopt, read);
  ASSERT_TRUE(fine.chunks);
  const int64_t fine_decoded = fine.chunks->stats().chunks_decoded;  // the stored-range pass
  for (const int factor : {2, 4}) {
    int level = -1;
    const Volume coarse = coarse_level_from_file(fine, path, read, {.factor = factor, .progress = {}}, &level);
    EXPECT_EQ(level, factor == 2 ? 1 : 2);
    EXPECT_EQ(coarse.dims, coarse_level_dims(fine.dims, factor));
    // Counted: the level's chunks were read (8 or 1), not one of the full resolution's.
    EXPECT_NE(coarse.notes.back().find(factor == 2 ? "(8 chunks read)" : "(1 chunks read)"), std::string::npos)
        << coarse.notes.back();
    EXPECT_EQ(fine.chunks->stats().chunks_decoded, fine_decoded);
    // The fine volume's box, as the built level has it.
    EXPECT_EQ(coarse.origin, fine.origin);
    EXPECT_EQ(glm::dvec3(coarse.dims) * coarse.spacing, fine.extent());
    // Within a stored step of the coarse level built from the full resolution
    // (numpy rounds each level's mean half to even and level 2 is the mean of
    // rounded means; make_coarse_level rounds the mean of the full resolution once).
    const Volume built = make_coarse_level(fine, {.factor = factor, .progress = {}});
    ASSERT_EQ(built.voxels.size(), coarse.voxels.size());
    int worst = 0;
    for (size_t i = 0; i < built.voxels.size(); ++i) worst = std::max(worst, std::abs(int(built.voxels[i]) - int(coarse.voxels[i])));
    std::cout << "factor " << factor << ": level " << level << ", largest difference from the built level " << worst << "\n";
    EXPECT_LE(worst, factor == 2 ? 1 : 2);
  }
}

TEST(PyramidLevel, AFarViewsPixelChoosesTheCoarsestLevelNotLargerThanIt) {
  const test::ScratchFolder scratch("pyramid_level");
  const std::string path = write_pyramid(scratch.dir);
  if (path.empty()) GTEST_SKIP() << "zarr-python is absent (Debian python3-zarr)";
  EXPECT_EQ(pyramid_level_for_spacing(path, {}, 0.4), 0);
  EXPECT_EQ(pyramid_level_for_spacing(path, {}, 1.0), 1);
  EXPECT_EQ(pyramid_level_for_spacing(path, {}, 1.9), 1);
  EXPECT_EQ(pyramid_level_for_spacing(path, {}, 30.0), 2);
  EXPECT_EQ(pyramid_level_within(path, {}, {32, 24, 20}), 1);
  EXPECT_EQ(pyramid_level_within(path, {}, {31, 31, 31}), 2);
  EXPECT_EQ(pyramid_level_within(path, {}, {10, 10, 10}), 0);  // level 2 is 16 x 12 x 10
}

TEST(PyramidLevel, AFarViewDrawsTheFilesLowerLevelAsTheRenderCommandChoosesIt) {
  const test::ScratchFolder scratch("pyramid_level");
  const std::string path = write_pyramid(scratch.dir);
  if (path.empty()) GTEST_SKIP() << "zarr-python is absent (Debian python3-zarr)";
  ReadParams read;
  read.chunked_reading = ReadParams::ChunkedReading::in_place;
  const Volume fine = read_volume(path, std::nullopt, read);
  int level = 0;
  const Volume coarse = coarse_level_from_file(fine, path, read, {.factor = 2, .progress = {}}, &level);
  ASSERT_EQ(level, 1);
  const int64_t fine_decoded = fine.chunks->stats().chunks_decoded;
  // The box is 32 x 24 x 20 world units; level 1's spacing is 1: an image
  // 16 pixels high (a few units a pixel) is a far view, one 512 high (a tenth) is not.
  for (const int pixels : {16, 512}) {
    CameraParams params;
    params.width = params.height = pixels;
    const Camera camera = make_volume_camera(fine, params);
    const double footprint = pixel_footprint(camera);
    const bool far = far_view_draws_level(camera, coarse);
    EXPECT_EQ(far, pixels == 16) << pixels << " pixels, " << footprint << " units a pixel";
    // The viewer's far view and `lamina render`'s level agree.
    EXPECT_EQ(far, pyramid_level_for_spacing(path, {}, footprint) >= 1) << pixels;
  }
  // Choosing read nothing of the full resolution.
  EXPECT_EQ(fine.chunks->stats().chunks_decoded, fine_decoded);
}

}  // namespace
}  // namespace lamina
