// Categorical presets on label volumes: slice3d and the reference
// classify each voxel's own label, so two labels never blend into a value
// between them, and slice3d converges to the reference.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "lamina/volume/readers.h"
#include "lamina/reference/reference.h"
#include "render/render_test_support.h"
#include "support/test_support.h"
#include "lamina/transfer/transfer_function.h"

namespace lamina {
namespace {

// 16^3 u8: label 2 where x < 8, label 4 beyond. Label 3 exists only in the preset.
Volume two_labels() {
  Volume v;
  v.dims = glm::ivec3(16);
  v.type = VoxelType::u8;
  v.source = "two-labels";
  for (int k = 0; k < 16; k++)
    for (int j = 0; j < 16; j++)
      for (int i = 0; i < 16; i++) v.voxels.push_back(i < 8 ? 2 : 4);
  update_stored_range(v);
  return v;
}

// Label 2 red, 3 green, 4 blue: green anywhere means 2 and 4 were blended.
TransferFunction red_green_blue(bool categorical) {
  TransferFunction tf;
  if (categorical) {
    tf = parse_transfer_function(
        R"({"Name": "rgb labels", "IndexedColors": [1, 0, 0, 0, 1, 0, 0, 0, 1],
            "Annotations": ["2", "two", "3", "three", "4", "four"]})",
        "labels.json");
  } else {
    tf = parse_transfer_function(R"({"Name": "rgb ramp", "RGBPoints": [2, 1, 0, 0, 3, 0, 1, 0, 4, 0, 0, 1]})",
                                 "ramp.json");
  }
  PlacementParams params;
  params.absolute = true;
  params.opacity = {{2, 0.5}, {4, 0.5}};
  return place_on_volume(tf, two_labels(), params);
}

double largest_green(const Image& image) {
  double g = 0;
  for (const glm::vec4& p : image.pixels) g = std::max(g, double(p.y));
  return g;
}

TEST(Categorical, LabelsNeverBlendIntoALabelBetweenThem) {
  const Volume volume = two_labels();
  // Looking across the boundary plane x = 8, at an angle.
  const Camera camera = test::view_camera(volume, 60, 20, 48);
  Context& context = test::shared_context(Backend::egl);
  const TransferFunction labels = red_green_blue(true);
  const Image gl = test::render_gl(context, volume, labels, camera);
  const Image reference = render_reference(volume, labels, camera);
  EXPECT_EQ(largest_green(gl), 0.0);
  EXPECT_EQ(largest_green(reference), 0.0);
  // Both labels are there.
  double red = 0, blue = 0;
  for (const glm::vec4& p : gl.pixels) {
    red = std::max(red, double(p.x));
    blue = std::max(blue, double(p.z));
  }
  EXPECT_GT(red, 0.3);
  EXPECT_GT(blue, 0.3);
  // The same values through a continuous colour map do blend into green at
  // the boundary (trilinear reconstruction): the check above can fail.
  const TransferFunction ramp = red_green_blue(false);
  EXPECT_GT(largest_green(test::render_gl(context, volume, ramp, camera)), 0.1);
  EXPECT_GT(largest_green(render_reference(volume, ramp, camera)), 0.1);
}

TEST(Categorical, Slice3dConvergesToTheReferenceOnASegmentedHead) {
  const std::string path = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Volume ct = read_volume(path);
  // Air 0, soft tissue 1, bone 2, thresholded in 12-bit CT numbers.
  Volume labels = ct;
  labels.type = VoxelType::u8;
  labels.source = "segmented head";
  labels.voxels.assign(size_t(ct.voxel_count()), 0);
  const std::vector<float> values = data_values(ct);
  for (size_t i = 0; i < values.size(); i++) labels.voxels[i] = values[i] < 500 ? 0 : values[i] < 1150 ? 1 : 2;
  update_stored_range(labels);
  const TransferFunction preset = parse_transfer_function(
      R"({"Name": "tissues", "IndexedColors": [0, 0, 0, 0.9, 0.6, 0.5, 1, 1, 0.9],
          "Annotations": ["0", "air", "1", "soft tissue", "2", "bone"]})",
      "tissues.json");
  PlacementParams placement;
  placement.opacity = parse_opacity_points("0:0,1:0.04,2:0.9", "--opacity");
  const TransferFunction tf = place_on_volume(preset, labels, placement);
  const Camera camera = test::view_camera(labels, 30, 20, 96);
  const Image reference = render_reference(labels, tf, camera);
  Context& context = test::shared_context(Backend::egl);
  double previous = 1;
  for (double per_voxel : {1.0, 2.0, 4.0}) {
    RenderParams params;
    params.sample_distance = std::min({labels.spacing.x, labels.spacing.y, labels.spacing.z}) / per_voxel;
    const ErrorMetrics e = compare_images(test::render_gl(context, labels, tf, camera, params), reference);
    std::cout << "segmented head, " << per_voxel << " samples per voxel: RMSE " << e.rmse << "\n";
    // Nearest-neighbour sampling misses or doubles a label at most once per
    // voxel face a ray crosses: the error falls with the sample distance.
    EXPECT_LT(e.rmse, previous);
    previous = e.rmse;
  }
  EXPECT_LT(previous, 0.01);
}

}  // namespace
}  // namespace lamina
