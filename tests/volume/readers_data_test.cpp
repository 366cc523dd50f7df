// The readers on the project's real datasets (data/): every voxel
// decoded bit-exactly (sha256 from the data README), dims, spacing, origin, range.
#include <gtest/gtest.h>

#include "support/test_support.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

struct SharedFile {
  const char* name;
  glm::ivec3 dims;
  VoxelType type;
  glm::dvec3 spacing;
  glm::dvec3 first_sample;  // the file's position of sample (0, 0, 0)
  double max;
  const char* sha256;
};

const SharedFile kFiles[] = {
    {"ct_head_vtk_headsq_64x64x93_i16.nrrd", {64, 64, 93}, VoxelType::i16, {3.2, 3.2, 1.5}, {0, 0, 0}, 3926,
     "74011a3339b1a56ca85c8c6920a46c0f80bddcc660bd9f78512888e06c496ce3"},
    {"ct_chest_lidc2_256x256x133_u8.vti", {256, 256, 133}, VoxelType::u8, {1.40625, 1.40625, 2.5}, {0, 0, 0}, 255,
     "d697a46dadafc1b2e08b9c088e7e78b905c3ddfa602f397992f54cd593ec8b25"},
    {"ct_engine_256x256x128_u8.vti", {256, 256, 128}, VoxelType::u8, {1, 1, 1}, {0, 0, 0}, 255,
     "15cf29cdde69cd6c8b5ab9eeef4d1bb21f276056da4111cb5069ebfbe5b6ff90"},
    {"ct_aneurism_256x256x256_u8.vti", {256, 256, 256}, VoxelType::u8, {1, 1, 1}, {0, 0, 0}, 255,
     "2826a66db406f19bdd9e38cfe42a80b861fbce34a947c24ce511f07f1c160b83"},
    {"ct_tooth_103x94x161_u8.nrrd", {103, 94, 161}, VoxelType::u8, {1, 1, 1}, {0, 0, 0}, 255,
     "1ae7d4681ad9b58c3778af0742f3c585354625a6aed232a181c93c669522172e"},
    {"mri_head_t1_seg3d_160x232x160_u8.nii.gz", {160, 232, 160}, VoxelType::u8, {1.0, 0.8984375, 0.8984375},
     {-388.26, -81.12, 405.42}, 255, "2ac9c1b3d932408248856e2a221da9fed1a7b5446d1aa4dd205a9513a88329eb"},
    {"sim_heptane_302x302x302_u8.nii.gz", {302, 302, 302}, VoxelType::u8, {1, 1, 1}, {-150, -150, -151}, 255,
     "de7d3be08a2d553a62f77ca4614a55e844424b4bf87bb2b8d692df35a031d7af"},
    {"sim_hydrogen_orbital_64x64x64_f32.vti", {64, 64, 64}, VoxelType::f32, {1, 1, 1}, {0, 0, 0}, 1,
     "789756a94c4e8b43d04f7f89455f568d2fdb8dcb2d2170b75e078edc1b56d0b2"},
    {"sim_ironprot_68x68x68_u8.nrrd", {68, 68, 68}, VoxelType::u8, {1, 1, 1}, {0, 0, 0}, 255,
     "e55377a16495bebf926293ad9b79205b6c47ce45f73186dfeb79c980de58899f"},
};

class SharedReaders : public ::testing::TestWithParam<SharedFile> {};

TEST_P(SharedReaders, DecodesExactly) {
  const SharedFile& f = GetParam();
  const std::string path = test::data_file(f.name);
  const Volume v = read_volume(path);
  EXPECT_EQ(v.dims, f.dims);
  EXPECT_EQ(v.type, f.type);
  EXPECT_EQ(v.source, path);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(v.spacing[a], f.spacing[a], 1e-6) << "axis " << a;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(v.direction[a][b], a == b ? 1.0 : 0.0, 1e-6);
  // origin is the box corner, half a voxel before the file's sample 0.
  const glm::dvec3 first = v.origin + v.direction * (0.5 * v.spacing);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(first[a], f.first_sample[a], 0.01) << "axis " << a;
  EXPECT_EQ(v.stored_range.min, 0.0);
  EXPECT_EQ(v.stored_range.max, f.max);
  EXPECT_EQ(v.voxels.size(), size_t(v.voxel_count()) * voxel_size(v.type));
  EXPECT_EQ(voxel_sha256(v), f.sha256);
}

INSTANTIATE_TEST_SUITE_P(AllFiles, SharedReaders, ::testing::ValuesIn(kFiles),
                         [](const ::testing::TestParamInfo<SharedFile>& info) {
                           std::string name = info.param.name;
                           for (char& c : name)
                             if (!std::isalnum(uint8_t(c))) c = '_';
                           return name;
                         });

TEST(SharedReaders, MriRescaleAndSform) {
  const std::string path = test::data_file("mri_head_t1_seg3d_160x232x160_u8.nii.gz");
  const Volume v = read_volume(path);
  EXPECT_NEAR(v.rescale_slope, 2.007843, 1e-6);
  EXPECT_EQ(v.rescale_intercept, 0.0);
  EXPECT_NEAR(data_range(v).max, 255 * 2.007843, 1e-3);
  EXPECT_NEAR(v.origin.x, -388.26 - 0.5, 0.01);
  EXPECT_NEAR(v.origin.y, -81.12 - 0.5 * 0.8984375, 0.01);
  EXPECT_NEAR(v.origin.z, 405.42 - 0.5 * 0.8984375, 0.01);
}

}  // namespace
}  // namespace lamina
