// slice3d on a part of a volume (distributed rendering): a renderer that
// holds only a box of bricks and its ghost voxels draws that box exactly as
// a renderer holding the whole volume does, for 8-, 16- and 32-bit data, in
// every mode, and refuses a part that lacks what its frame samples.
#include <gtest/gtest.h>

#include <cmath>

#include "lamina/common/error.h"
#include "lamina/distributed/volume_parts.h"
#include "lamina/paging/page_fill.h"
#include "render/render_test_support.h"
#include "lamina/render/slice3d/renderer.h"
#include "lamina/volume/phantoms.h"

namespace lamina {
namespace {

// The Marschner-Lobb phantom stored as `type`.
Volume phantom(VoxelType type) { return test::quantised_phantom({37, 30, 27}, type); }

TransferFunction translucent_tf(const Volume& v) { return test::translucent_band_tf(v, 0.3, 0.5); }

TEST(VolumePart, APartDrawsItsBoxAsTheWholeVolumeDoes) {
  Context& context = test::shared_context(Backend::egl);
  for (VoxelType type : {VoxelType::u8, VoxelType::i16, VoxelType::f32}) {
    const auto volume = std::make_shared<const Volume>(phantom(type));
    const TransferFunction tf = translucent_tf(*volume);
    Slice3dRenderer whole(context);
    whole.share_volume(volume);
    whole.set_transfer_function(tf);
    const BrickGrid grid = make_brick_grid(volume->dims, volume->spacing, Slice3dOptions{}.brick_size);
    // An inner box, its ghosts cut from the volume on every side but one.
    const BrickBox box{{1, 1, 0}, {3, 3, 1}};
    for (const test::CompositingMode& mode : test::kCompositingModes)
      for (bool perspective : {false, true}) {
        const Camera camera = test::view_camera(*volume, 35, 20, 64, perspective, perspective ? 1.5 : 1.0);
        RenderParams params;
        mode.apply(params);
        params.early_termination = false;
        params.owned_bricks = box;
        const FrameStats whole_stats = whole.draw(camera, params);
        const Image expected = whole.read_image();

        const VoxelRegion region = owned_region(grid, box, slice3d_ghost_voxels(*volume, camera, params));
        Slice3dRenderer part(context);
        part.share_volume_part({volume_geometry(*volume), std::make_shared<const Volume>(copy_region(*volume, region)),
                                region.first, volume_brick_ranges(grid, *volume)});
        part.set_transfer_function(tf);
        const FrameStats part_stats = part.draw(camera, params);
        const Image got = part.read_image();
        const std::string what = std::string(to_string(type)) + " " + mode.name + (perspective ? " perspective" : "");
        EXPECT_GT(covered_fraction(expected), 0.02) << what;
        EXPECT_LE(compare_images(got, expected).max_abs, 1e-6) << what;
        EXPECT_EQ(part_stats.bricks_drawn, whole_stats.bricks_drawn) << what;
        // Its texture (power-of-two sides for 16 and 32 bits) holds the box and ghosts, not the volume.
        EXPECT_LT(part_stats.texture_bytes, whole_stats.texture_bytes * 3 / 4) << what;
      }
  }
}

TEST(VolumePart, APartWithoutItsGhostsOrOwnedBricksIsRefused) {
  Context& context = test::shared_context(Backend::egl);
  const auto volume = std::make_shared<const Volume>(phantom(VoxelType::u8));
  const BrickGrid grid = make_brick_grid(volume->dims, volume->spacing, Slice3dOptions{}.brick_size);
  const BrickBox box{{1, 1, 0}, {4, 3, 2}};
  const Camera camera = test::view_camera(*volume, 35, 20, 32, false, 1.0);
  RenderParams params;
  params.shading = true;  // two ghost voxels
  const VoxelRegion thin = owned_region(grid, box, 1);
  Slice3dRenderer part(context);
  part.share_volume_part({volume_geometry(*volume), std::make_shared<const Volume>(copy_region(*volume, thin)),
                          thin.first, volume_brick_ranges(grid, *volume)});
  part.set_transfer_function(translucent_tf(*volume));
  EXPECT_THROW(part.draw(camera, params), Error);  // no owned bricks
  params.owned_bricks = box;
  EXPECT_THROW(part.draw(camera, params), Error);  // one ghost voxel where shading needs two
  params.shading = false;
  EXPECT_NO_THROW(part.draw(camera, params));
}

}  // namespace
}  // namespace lamina
