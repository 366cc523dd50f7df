// The shear-warp renderer against the exact images: the analytic box and the
// reference renderer on real CT, in axis, oblique, 45-degree and perspective
// views at several sample rates (the error must fall as the rate rises);
// shading and MIP; a transfer-function change against a fresh renderer; a
// frame into a reused image; 1 vs N threads; the encodings' size and the
// views and budgets it refuses.
#include <gtest/gtest.h>

#include <memory>

#include "lamina/common/error.h"
#include "lamina/image/image.h"
#include "lamina/reference/reference.h"
#include "lamina/shearwarp/shear_warp.h"
#include "support/analytic_box.h"
#include "support/test_support.h"
#include "support/view_camera.h"
#include "lamina/volume/phantoms.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

using test::view_camera;

Image shear_warp(const std::shared_ptr<const Volume>& volume, const TransferFunction& tf, const Camera& camera,
                 const ShearWarpParams& params = {}, ShearWarpStats* stats = nullptr) {
  ShearWarp renderer;
  renderer.set_volume(volume);
  renderer.set_transfer_function(tf);
  Image image = renderer.render(camera, params);
  if (stats) *stats = renderer.stats();
  return image;
}

double rmse(const Image& a, const Image& b) { return compare_images(a, b).rmse; }

ShearWarpParams at_distance(double d) {
  ShearWarpParams p;
  p.sample_distance = d;
  return p;
}

struct View {
  const char* name;
  double azimuth, elevation;
  bool perspective;
};
constexpr View kViews[] = {{"axis", 0, 0, false},
                           {"oblique", 30, 20, false},
                           {"45-degree", 45, 0, false},
                           {"perspective", 25, 15, true}};

// The box of constant density: every view and rate against its exact image.
TEST(ShearWarpBox, ConvergesToTheAnalyticImage) {
  PhantomParams pp;
  pp.dims = {24, 20, 28};
  pp.spacing = {1.0, 1.25, 0.9};
  const auto volume = std::make_shared<const Volume>(make_constant_box(pp));
  const glm::dvec3 rgb(0.9, 0.6, 0.3);
  const TransferFunction tf = test::constant_tf(rgb, 0.08, 1.0);
  for (const View& v : kViews) {
    const Camera camera = view_camera(*volume, v.azimuth, v.elevation, 96, v.perspective);
    const Image exact = test::analytic_box_image(*volume, camera, rgb, 0.08, 1.0);
    double previous = 1;
    for (double d : {1.0, 0.5, 0.25}) {
      const double e = rmse(shear_warp(volume, tf, camera, at_distance(d)), exact);
      // Measured: 0.083 / 0.052 / 0.0061 on the axis view, whose silhouette
      // is a step the coarse intermediate image of a low rate blurs; 0.002-0.007 oblique.
      EXPECT_LT(e, d > 0.3 ? 0.1 : 0.01) << v.name << " d=" << d;
      EXPECT_LE(e, previous * 1.05) << v.name << " d=" << d;
      previous = e;
    }
  }
}

class ShearWarpHead : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
    volume_ = std::make_shared<const Volume>(read_volume(path));
    tf_ = resolve_transfer_function("", *volume_);
  }
  std::shared_ptr<const Volume> volume_;
  TransferFunction tf_;
};

// Real CT against the reference: the error falls as the rate rises in every
// view, and at 45 degrees it is no more than 1.5x the axis view's.
TEST_F(ShearWarpHead, ConvergesToTheReference) {
  constexpr int kSize = 80;
  const double voxel = 1.5;  // the smallest spacing
  const double distances[] = {voxel, voxel / 2, voxel / 4};
  double axis_error[3] = {0, 0, 0};
  for (const View& v : kViews) {
    const Camera camera = view_camera(*volume_, v.azimuth, v.elevation, kSize, v.perspective);
    const Image reference = render_reference(*volume_, tf_, camera);
    double previous = 1;
    for (int i = 0; i < 3; ++i) {
      const double e = rmse(shear_warp(volume_, tf_, camera, at_distance(distances[i])), reference);
      // Measured: 0.012-0.017 at one sample per voxel, 0.0035-0.0068 at two,
      // 0.0009-0.0019 at four (bilinear warp at one, Catmull-Rom above).
      EXPECT_LT(e, i == 0 ? 0.025 : i == 1 ? 0.01 : 0.004) << v.name << " d=" << distances[i];
      EXPECT_LE(e, previous * 1.05) << v.name << " d=" << distances[i];
      previous = e;
      if (std::string(v.name) == "axis") axis_error[i] = e;
      if (std::string(v.name) == "45-degree") {
        EXPECT_LE(e, 1.5 * axis_error[i]) << "d=" << distances[i];
      }
    }
  }
}

// The intermediate image is the voxel lattice at one sample per voxel or
// fewer, whatever the final image's size, and finer only where the rate asks.
TEST_F(ShearWarpHead, IntermediateImageFollowsTheVoxelsNotTheFinalImage) {
  ShearWarpStats small, large, dense;
  (void)shear_warp(volume_, tf_, view_camera(*volume_, 30, 20, 128), at_distance(6), &small);
  (void)shear_warp(volume_, tf_, view_camera(*volume_, 30, 20, 512), at_distance(6), &large);
  EXPECT_EQ(small.intermediate_width, large.intermediate_width);
  EXPECT_EQ(small.intermediate_height, large.intermediate_height);
  // 64 x 93 voxels seen from (30, 20): about that many pixels, not 512^2.
  EXPECT_LT(int64_t(large.intermediate_width) * large.intermediate_height, 64 * 93 * 3);
  EXPECT_EQ(large.warp_filter, WarpFilter::bilinear);
  (void)shear_warp(volume_, tf_, view_camera(*volume_, 30, 20, 512), at_distance(0.75), &dense);
  EXPECT_GT(dense.intermediate_width, 3 * large.intermediate_width);
  EXPECT_EQ(dense.warp_filter, WarpFilter::catmull_rom);
}

// Either warp filter, forced at every rate, converges to the reference, the
// bilinear one within 30% of Catmull-Rom's error, and the 45-degree view
// within 1.5x the axis view's.
TEST_F(ShearWarpHead, BothWarpFiltersConverge) {
  double axis[2][2] = {};  // [rate][filter]
  for (const View& v : {kViews[0], kViews[2]}) {
    const Camera camera = view_camera(*volume_, v.azimuth, v.elevation, 64);
    const Image reference = render_reference(*volume_, tf_, camera);
    double error[2][2] = {};
    for (int rate = 0; rate < 2; ++rate)
      for (int f = 0; f < 2; ++f) {
        ShearWarpParams p = at_distance(rate == 0 ? 1.5 : 0.375);
        p.warp_filter = f == 0 ? WarpFilterChoice::bilinear : WarpFilterChoice::catmull_rom;
        error[rate][f] = rmse(shear_warp(volume_, tf_, camera, p), reference);
      }
    for (int f = 0; f < 2; ++f) {
      EXPECT_LT(error[1][f], 0.6 * error[0][f]) << v.name << " filter " << f;
      for (int rate = 0; rate < 2; ++rate) {
        if (v.azimuth == 0) {
          axis[rate][f] = error[rate][f];
        } else {
          EXPECT_LE(error[rate][f], 1.5 * axis[rate][f]) << v.name << " rate " << rate << " filter " << f;
        }
      }
    }
    for (int rate = 0; rate < 2; ++rate) EXPECT_LE(error[rate][0], 1.3 * error[rate][1] + 0.0005) << v.name;
  }
}

TEST_F(ShearWarpHead, ShadingAndMipMatchTheReference) {
  const Camera camera = view_camera(*volume_, 30, 20, 80);
  ReferenceParams shaded;
  shaded.shading = true;
  ShearWarpParams p = at_distance(0.75);
  p.shading = true;
  const double shading_error = rmse(shear_warp(volume_, tf_, camera, p), render_reference(*volume_, tf_, camera, shaded));
  ReferenceParams mip;
  mip.mip = true;
  p.shading = false;
  p.mip = true;
  const double mip_error = rmse(shear_warp(volume_, tf_, camera, p), render_reference(*volume_, tf_, camera, mip));
  // Measured: 0.0032 and 0.0042.
  EXPECT_LT(shading_error, 0.012);
  EXPECT_LT(mip_error, 0.015);
}

// A new transfer function re-classifies only the bricks it can change, and
// the frame is the one a fresh renderer gives.
TEST_F(ShearWarpHead, TransferFunctionChangeMatchesAFreshRenderer) {
  const Camera camera = view_camera(*volume_, 30, 20, 64);
  TransferFunction bone = resolve_transfer_function("ct-bone", *volume_);
  ShearWarp renderer;
  renderer.set_volume(volume_);
  renderer.set_transfer_function(tf_);
  const int64_t all = renderer.stats().bricks_reclassified;
  (void)renderer.render(camera, {});
  renderer.set_transfer_function(bone);
  const Image changed = renderer.render(camera, {});
  const int64_t again = renderer.stats().bricks_reclassified;
  const Image fresh = shear_warp(volume_, bone, camera);
  EXPECT_EQ(rmse(changed, fresh), 0.0);
  EXPECT_EQ(compare_images(changed, fresh).max_abs, 0.0);
  EXPECT_GT(again, 0);
  EXPECT_LT(again, all);
  // The same function again changes nothing.
  renderer.set_transfer_function(bone);
  EXPECT_EQ(compare_images(renderer.render(camera, {}), fresh).max_abs, 0.0);
}

// A frame into an image that holds another frame (or anything else) of the
// same size is the frame a fresh image gets: the warp writes every pixel.
TEST_F(ShearWarpHead, AReusedImageGivesTheFreshImage) {
  ShearWarp renderer;
  renderer.set_volume(volume_);
  renderer.set_transfer_function(tf_);
  for (const View& v : kViews) {
    const Camera camera = view_camera(*volume_, v.azimuth, v.elevation, 72, v.perspective);
    const Image fresh = shear_warp(volume_, tf_, camera, at_distance(3.0));
    Image reused(72, 72, glm::vec4(0.5f, 0.25f, 0.75f, 1.0f));
    renderer.render(camera, at_distance(3.0), reused);
    EXPECT_EQ(compare_images(reused, fresh).max_abs, 0.0) << v.name;
    // Then another view and rate into the same buffer, and back.
    renderer.render(view_camera(*volume_, v.azimuth + 40, v.elevation - 30, 72, v.perspective), at_distance(1.0),
                    reused);
    renderer.render(camera, at_distance(3.0), reused);
    EXPECT_EQ(compare_images(reused, fresh).max_abs, 0.0) << v.name;
    EXPECT_GT(covered_fraction(fresh), 0.05) << v.name;
    EXPECT_LT(covered_fraction(fresh), 0.95) << v.name;
  }
}

TEST_F(ShearWarpHead, OneAndManyThreadsGiveTheSameImage) {
  for (const View& v : kViews) {
    const Camera camera = view_camera(*volume_, v.azimuth, v.elevation, 72, v.perspective);
    // 1.5 samples per voxel: a refined intermediate image and the Catmull-Rom warp.
    ShearWarpParams one = at_distance(1.0), many = at_distance(1.0);
    one.threads = 1;
    many.threads = 5;
    one.shading = many.shading = true;
    EXPECT_EQ(compare_images(shear_warp(volume_, tf_, camera, one), shear_warp(volume_, tf_, camera, many)).max_abs, 0.0)
        << v.name;
  }
}

TEST_F(ShearWarpHead, SkippingChangesNothingButTheWork) {
  const Camera camera = view_camera(*volume_, 30, 20, 72);
  ShearWarpParams skip, all;
  all.skip_empty_space = all.early_termination = false;
  ShearWarpStats skip_stats, all_stats;
  const Image a = shear_warp(volume_, tf_, camera, skip, &skip_stats);
  const Image b = shear_warp(volume_, tf_, camera, all, &all_stats);
  // Early termination may leave at most 1/4096 of a ray's light out.
  EXPECT_LT(compare_images(a, b).max_abs, 1.0 / 1024);
  EXPECT_LT(skip_stats.samples, all_stats.samples / 2);
}

// The views it cannot factorise, and a budget its encodings exceed, are refused.
TEST_F(ShearWarpHead, RefusesAnEyeInsideTheBoxAndATooSmallBudget) {
  const Camera inside = view_camera(*volume_, 10, 10, 64, true, 20.0);
  EXPECT_THROW(shear_warp(volume_, tf_, inside), Error);
  ShearWarpParams tight;
  tight.memory_bytes = 1000;
  EXPECT_THROW(shear_warp(volume_, tf_, view_camera(*volume_, 0, 0, 64), tight), Error);
}

// The encodings of all three axes take less than the volume's own bytes for
// the shared CT volumes under their default presets.
TEST(ShearWarpEncoding, AllThreeAxesTakeLessThanTheVolume) {
  for (const char* name : {"ct_head_vtk_headsq_64x64x93_i16.nrrd", "ct_engine_256x256x128_u8.vti",
                           "ct_tooth_103x94x161_u8.nrrd", "ct_chest_lidc2_256x256x133_u8.vti"}) {
    const std::string path = test::data_file(name);
    const auto volume = std::make_shared<const Volume>(read_volume(path));
    ShearWarp renderer;
    renderer.set_volume(volume);
    renderer.set_transfer_function(resolve_transfer_function("", *volume));
    for (auto [azimuth, elevation] : {std::pair{0.0, 0.0}, {90.0, 0.0}, {0.0, 90.0}})
      (void)renderer.render(view_camera(*volume, azimuth, elevation, 16), {});
    EXPECT_EQ(renderer.stats().axes_encoded, 3) << name;
    const int64_t bytes = renderer.encoding().bytes(), volume_bytes = int64_t(volume->voxels.size());
    EXPECT_LT(bytes, volume_bytes) << name;
  }
}

}  // namespace
}  // namespace lamina
