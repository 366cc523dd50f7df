// slice3d over a volume left in its chunks (an OME-Zarr array zarr-python
// writes, read with ChunkedReading::in_place): the pages are filled from the
// chunks they overlap through a chunk cache far smaller than the volume, and
// the image is the one of the whole volume in one texture.
#include <gtest/gtest.h>

#include <cstdlib>

#include "render/render_test_support.h"
#include "support/test_support.h"
#include "lamina/common/parallel.h"
#include "lamina/render/render_session.h"
#include "lamina/render/slice3d/renderer.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/volume/histogram.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/zarr_writer.h"

namespace lamina {
namespace {

// A 90 x 76 x 58 (x y z) u8 array, a smooth blob on a ramp, in blosc chunks
// of 16^3 (6 x 5 x 4 = 120 chunks, the last ones partial), or "" when
// zarr-python is absent.
std::string write_array(const std::string& dir) {
  const std::string path = dir + "/blob.zarr";
  const std::string script =
      "import sys\n"
      "try:\n import numpy as np, zarr\nexcept ImportError:\n sys.exit(77)\n"
      "z, y, x = np.meshgrid(np.linspace(-1, 1, 58), np.linspace(-1, 1, 76), np.linspace(-1, 1, 90), indexing='ij')\n"
      "v = 200 * np.exp(-3 * (x * x + y * y + z * z)) + 40 * (x + 1) + 10 * np.sin(9 * y)\n"
      "zarr.save_array(sys.argv[1], np.clip(v, 0, 255).astype('u1'), chunks=(16, 16, 16))\n";
  return test::write_with_python(script, path, dir);
}

TEST(ChunkedRender, PagesFilledFromChunksGiveTheWholeVolumesImageWithinTheCache) {
  Context& context = test::shared_context(Backend::egl);
  const test::ScratchFolder scratch("chunked_render");
  const std::string path = write_array(scratch.dir);
  if (path.empty()) GTEST_SKIP() << "zarr-python is absent (Debian python3-zarr)";
  const Volume whole = read_volume(path);
  ASSERT_FALSE(whole.chunks);
  ReadParams params;
  params.memory_mb = 2;  // a chunk cache of 256 KiB (an eighth) for a volume of 397 KB
  params.chunked_reading = ReadParams::ChunkedReading::in_place;
  const Volume chunked = read_volume(path, std::nullopt, params);
  ASSERT_TRUE(chunked.chunks);
  EXPECT_TRUE(chunked.voxels.empty());
  EXPECT_EQ(chunked.stored_range.min, whole.stored_range.min);
  EXPECT_EQ(chunked.stored_range.max, whole.stored_range.max);
  EXPECT_EQ(make_histogram(chunked).counts, make_histogram(whole).counts);

  const TransferFunction tf = test::translucent_tf(90);
  const Slice3dOptions single{.texel_format = TexelFormat::native};
  Slice3dOptions paged = single;
  paged.page_size = 32;  // 3 x 3 x 2 pages
  paged.max_pages = 4;   // a frame streams through the pool in runs
  Slice3dRenderer one(context, single), streamed(context, paged);
  one.share_volume(std::make_shared<const Volume>(whole));
  streamed.share_volume(std::make_shared<const Volume>(chunked));
  for (Slice3dRenderer* r : {&one, &streamed}) r->set_transfer_function(tf);
  for (const double azimuth : {0.0, 35.0, 120.0}) {
    const Camera camera = test::view_camera(whole, azimuth, 20, 64);
    RenderParams render;
    render.shading = azimuth > 100;
    one.draw(camera, render);
    const Image reference = one.read_image();
    const FrameStats stats = streamed.draw(camera, render);
    const Image image = streamed.read_image();
    EXPECT_FALSE(one.paged());
    EXPECT_TRUE(streamed.paged());
    EXPECT_GT(stats.page_runs, 1) << azimuth;
    EXPECT_GT(covered_fraction(reference), 0.1);
    const double difference = compare_images(image, reference).max_abs;
    std::cout << "azimuth " << azimuth << ": " << stats.page_runs << " runs, " << stats.pages_uploaded
              << " pages uploaded; paged from chunks vs one texture max " << difference << "\n";
    EXPECT_LE(difference, 1e-6) << azimuth;
  }
  // Counted: the decoded chunks alive at once never exceeded the cache and
  // the chunks the decoding threads hold, well under the volume.
  const ChunkStats s = chunked.chunks->stats();
  const int64_t chunk_bytes = 16 * 16 * 16, volume_bytes = whole.voxel_count();
  const int64_t bound = int64_t(chunked.chunks->cache_capacity()) + int64_t(worker_count()) * chunk_bytes;
  std::cout << s.chunks_decoded << " chunks decoded (" << s.cache_hits << " cache hits), peak decoded "
            << s.peak_decoded_bytes << " bytes, bound " << bound << ", volume " << volume_bytes << "\n";
  EXPECT_GT(s.chunks_decoded, chunked.chunks->chunk_count());  // the cache is too small to keep them all
  EXPECT_LE(s.peak_decoded_bytes, bound);
  EXPECT_LT(s.peak_decoded_bytes, volume_bytes);
}

// A far view (a pixel covers about 7 voxels) of an OME-Zarr that `lamina
// convert`'s writer made with a pyramid: the level pyramid_level_for_spacing
// picks (level 1 of 2) renders, within a stated bound, the image of the full
// resolution seen from there.
TEST(ChunkedRender, AFarViewOfThePyramidsLowerLevelAgreesWithTheFullResolution) {
  const test::ScratchFolder scratch("chunked_render");
  const Volume whole = test::quantised_phantom({96, 96, 96}, VoxelType::u8);
  const std::string path = scratch.dir + "/phantom.zarr";
  write_ome_zarr(whole, [&](int z, int n) {
    Volume slab = volume_geometry(whole);
    slab.dims.z = n;
    const size_t plane = size_t(whole.dims.x) * size_t(whole.dims.y);
    slab.voxels = VoxelBuffer(std::vector<uint8_t>(whole.voxels.begin() + ptrdiff_t(plane * size_t(z)),
                                                   whole.voxels.begin() + ptrdiff_t(plane * size_t(z + n))));
    return slab;
  }, path, ConvertParams{.chunk = 32, .progress = {}});
  ASSERT_EQ(pyramid_levels(path), 2);
  CameraParams far{.azimuth = 30, .elevation = 20, .zoom = 0.5, .width = 48, .height = 48};
  const Camera camera = make_volume_camera(whole, far);
  const double pixel = 2 * camera.half_height / camera.height;
  ReadParams read;
  read.level = pyramid_level_for_spacing(path, {}, pixel);
  EXPECT_EQ(read.level, 1) << "pixel " << pixel;
  const auto level = std::make_shared<const Volume>(read_volume(path, std::nullopt, read));
  const auto full = std::make_shared<const Volume>(read_volume(path));
  EXPECT_EQ(level->dims, glm::ivec3(48));
  RenderSession session(Backend::egl);
  FrameParams params;
  params.camera = far;
  TransferFunction tf = test::translucent_tf(90);
  const Image reference = session.render(full, tf, params).image;
  const Image image = session.render(level, tf, params).image;
  const ErrorMetrics e = compare_images(image, reference);
  std::cout << "far view, pixel " << pixel << " voxels: level 1 vs full resolution RMSE " << e.rmse << ", max "
            << e.max_abs << "\n";
  EXPECT_GT(covered_fraction(reference), 0.05);
  EXPECT_LE(e.rmse, 0.01);
}

TEST(ChunkedRender, ModesThatHoldTheVolumeRefuseOneLeftInItsChunks) {
  const test::ScratchFolder scratch("chunked_render");
  const std::string path = write_array(scratch.dir);
  if (path.empty()) GTEST_SKIP() << "zarr-python is absent (Debian python3-zarr)";
  ReadParams params;
  params.chunked_reading = ReadParams::ChunkedReading::in_place;
  const Volume chunked = read_volume(path, std::nullopt, params);
  try {
    render_reference_frame(chunked, test::translucent_tf(90), {});
    FAIL() << "the reference rendered a volume it does not hold";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::bad_input);
    EXPECT_NE(std::string(e.what()).find("blob.zarr"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("slice3d pages it"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lamina
