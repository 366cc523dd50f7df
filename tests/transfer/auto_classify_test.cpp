// Automatic classification on the CT head of data/ and on a synthetic volume
// with three known materials.
#include <gtest/gtest.h>

#include <cstring>

#include "support/test_support.h"
#include "lamina/transfer/auto_classify.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

TEST(AutoClassify, FindsSkinAndBoneInTheCtHead) {
  const std::string path = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Volume head = read_volume(path);
  const Classification c = classify_automatically(make_histogram(head));
  for (const Material& m : c.materials) std::cout << "  material peak " << m.peak << " [" << m.low << ", " << m.high << "]\n";
  // Histogram (50-unit bins): air 0..150, a plateau of partial-volume voxels
  // 200..900 (~1100 each), the soft-tissue peak 1050..1100 (56760), then bone
  // as a long flat tail from ~1200 (2087, 1906, ...) to 2500.
  ASSERT_GE(c.materials.size(), 3u);
  ASSERT_EQ(c.boundaries.size(), c.materials.size() - 1);
  EXPECT_LT(c.materials[0].peak, 150);                   // air
  EXPECT_GT(c.boundaries[0], 450);                       // air / skin: VTK's skin iso is 500
  EXPECT_LT(c.boundaries[0], 700);
  EXPECT_GT(c.materials[1].peak, 1000);                  // soft tissue
  EXPECT_LT(c.materials[1].peak, 1150);
  EXPECT_GT(c.boundaries[1], 1100);                      // tissue / bone: VTK's bone iso is 1150
  EXPECT_LT(c.boundaries[1], 1350);
  EXPECT_GT(c.materials[2].peak, 1300);                  // bone
  const TransferFunction& tf = c.transfer_function;
  EXPECT_EQ(opacity_at(tf, 100), 0.0);
  EXPECT_GT(opacity_at(tf, 1070), 0.0);
  EXPECT_GT(opacity_at(tf, 1800), 2 * opacity_at(tf, 1070));
  // Distinct colours for tissue and bone.
  EXPECT_GT(glm::length(color_at(tf, 1070) - color_at(tf, 1800)), 0.2);
}

// A 40^3 i16 volume: background 100, a ball at 800, a smaller ball inside it
// at 2000, each with +-20 of deterministic noise.
Volume three_materials() {
  Volume v;
  v.dims = {40, 40, 40};
  v.type = VoxelType::i16;
  v.voxels.resize(size_t(v.voxel_count()) * 2);
  uint32_t state = 12345;
  for (int k = 0; k < 40; k++) {
    for (int j = 0; j < 40; j++) {
      for (int i = 0; i < 40; i++) {
        const double r = std::sqrt((i - 19.5) * (i - 19.5) + (j - 19.5) * (j - 19.5) + (k - 19.5) * (k - 19.5));
        const int base = r < 8 ? 2000 : r < 16 ? 800 : 100;
        state = state * 1664525u + 1013904223u;
        const int16_t value = int16_t(base + int(state >> 24) % 41 - 20);
        std::memcpy(&v.voxels[v.index(i, j, k) * 2], &value, 2);
      }
    }
  }
  update_stored_range(v);
  return v;
}

TEST(AutoClassify, FindsThreeSyntheticMaterials) {
  const Classification c = classify_automatically(make_histogram(three_materials()));
  ASSERT_EQ(c.materials.size(), 3u);
  EXPECT_NEAR(c.materials[0].peak, 100, 25);
  EXPECT_NEAR(c.materials[1].peak, 800, 25);
  EXPECT_NEAR(c.materials[2].peak, 2000, 25);
  ASSERT_EQ(c.boundaries.size(), 2u);
  EXPECT_GT(c.boundaries[0], 120);
  EXPECT_LT(c.boundaries[0], 780);
  EXPECT_GT(c.boundaries[1], 820);
  EXPECT_LT(c.boundaries[1], 1980);
  const TransferFunction& tf = c.transfer_function;
  EXPECT_EQ(opacity_at(tf, 100), 0.0);
  EXPECT_GT(opacity_at(tf, 800), 0.0);
  EXPECT_GT(opacity_at(tf, 2000), opacity_at(tf, 800));
  // The materials tile the range, boundaries in between.
  EXPECT_EQ(c.materials[0].high, c.materials[1].low);
  EXPECT_EQ(c.materials[1].high, c.boundaries[1]);
}

TEST(AutoClassify, LimitsTheMaterialCount) {
  AutoClassifyParams params;
  params.max_materials = 2;
  const Classification c = classify_automatically(make_histogram(three_materials()), params);
  ASSERT_EQ(c.materials.size(), 2u);
  EXPECT_NEAR(c.materials[0].peak, 100, 25);
}

TEST(AutoClassify, DegenerateHistogramsStillGiveATransferFunction) {
  Histogram empty;
  empty.range = {0, 1};
  const Classification none = classify_automatically(empty);
  ASSERT_EQ(none.materials.size(), 1u);
  EXPECT_TRUE(none.boundaries.empty());
  EXPECT_GT(opacity_at(none.transfer_function, 1), 0.0);
  Histogram flat;
  flat.range = {0, 10};
  flat.counts.assign(10, 7);
  const Classification one = classify_automatically(flat);
  ASSERT_EQ(one.materials.size(), 1u);
  EXPECT_FALSE(one.transfer_function.opacities.empty());
}

}  // namespace
}  // namespace lamina
