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

// The phantom, its transfer function, a renderer holding all of it, its brick grid.
struct WholeVolume {
  std::shared_ptr<const Volume> volume;
  TransferFunction tf;
  Slice3dRenderer renderer;
  BrickGrid grid;
  WholeVolume(Context& context, VoxelType type)
      : volume(std::make_shared<const Volume>(phantom(type))),
        tf(translucent_tf(*volume)),
        renderer(context),
        grid(make_brick_grid(volume->dims, volume->spacing, Slice3dOptions{}.brick_size)) {
    renderer.share_volume(volume);
    renderer.set_transfer_function(tf);
  }
};

TEST(VolumePart, APartDrawsItsBoxAsTheWholeVolumeDoes) {
  Context& context = test::shared_context(Backend::egl);
  for (VoxelType type : {VoxelType::u8, VoxelType::i16, VoxelType::f32}) {
    WholeVolume w(context, type);
    auto& [volume, tf, whole, grid] = w;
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

// A host that cuts the volume itself (ParaView's pieces, which share a
// layer of samples) gives each part the box up to the plane of the samples
// it shares (RenderParams::owned_box): two parts cut at a sample plane, each
// holding its samples up to that plane and the ghosts its frame needs, draw
// their boxes as the whole volume does, and the two composited front to
// back are the whole volume's image.
TEST(VolumePart, PartsCutAtASharedSamplePlaneAddUpToTheWholeVolume) {
  Context& context = test::shared_context(Backend::egl);
  for (VoxelType type : {VoxelType::u8, VoxelType::f32}) {
    WholeVolume w(context, type);
    auto& [volume, tf, whole, grid] = w;
    const int shared = 15;  // the sample both parts hold; not on a brick line
    const double plane = (shared + 0.5) * volume->spacing.x;
    const Box all{glm::dvec3(0.0), glm::dvec3(volume->dims) * volume->spacing};
    Box lower = all, upper = all;
    lower.max.x = upper.min.x = plane;
    for (const test::CompositingMode& mode : test::kCompositingModes) {
      if (mode.mip) continue;  // parts of a MIP frame composite by maximum (src/distributed)
      for (bool perspective : {false, true}) {
        const Camera camera = test::view_camera(*volume, 35, 20, 64, perspective, perspective ? 1.5 : 1.0);
        RenderParams params;
        mode.apply(params);
        params.early_termination = false;
        whole.draw(camera, params);
        const Image full = whole.read_image();
        const int ghost = slice3d_ghost_voxels(*volume, camera, params);
        const std::string what = std::string(to_string(type)) + " " + mode.name + (perspective ? " perspective" : "");
        Image parts[2];
        for (int side = 0; side < 2; ++side) {
          params.owned_box = side ? upper : lower;
          whole.draw(camera, params);
          const Image expected = whole.read_image();
          const int first = side ? shared - (ghost - 1) : 0;
          const int end = side ? volume->dims.x : std::min(shared + ghost, volume->dims.x);
          const VoxelRegion region{{first, 0, 0}, {end - first, volume->dims.y, volume->dims.z}};
          Slice3dRenderer part(context);
          part.share_volume_part({volume_geometry(*volume), std::make_shared<const Volume>(copy_region(*volume, region)),
                                  region.first, volume_brick_ranges(grid, *volume)});
          part.set_transfer_function(tf);
          part.draw(camera, params);
          parts[side] = part.read_image();
          EXPECT_GT(covered_fraction(expected), 0.02) << what << " side " << side;
          EXPECT_LE(compare_images(parts[side], expected).max_abs, 1e-6) << what << " side " << side;
        }
        params.owned_box.reset();
        // The part on the eye's side of the plane is in front.
        const glm::dvec3 eye = camera.eye - volume->origin;
        const bool upper_first = perspective ? eye.x > plane : camera.forward.x < 0;
        const Image& front = parts[upper_first ? 1 : 0];
        Image composite = parts[upper_first ? 0 : 1];
        for (size_t i = 0; i < composite.pixels.size(); ++i)
          composite.pixels[i] = front.pixels[i] + (1.0f - front.pixels[i].w) * composite.pixels[i];
        // A layer of samples left out (a voxel's gap between the boxes) is
        // about 0.3 here; 8-bit data's parts differ from the whole by up to
        // 0.03 where they meet, 32-bit data's by float rounding.
        EXPECT_LE(compare_images(composite, full).max_abs, type == VoxelType::u8 ? 0.04 : 1e-4) << what;
      }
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
