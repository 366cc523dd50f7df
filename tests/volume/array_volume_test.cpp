// A Volume over memory it does not own (VoxelBuffer::view, make_array_volume):
// no copy while only read, a private copy on the first write, the owner kept
// alive by every copy of the Volume, and the readers' checks.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/volume/array_volume.h"

namespace lamina {
namespace {

TEST(VoxelBuffer, ViewsUntilWrittenThenCopies) {
  auto bytes = std::make_shared<std::vector<uint8_t>>(std::vector<uint8_t>{1, 2, 3, 4});
  std::weak_ptr<std::vector<uint8_t>> alive = bytes;
  VoxelBuffer view = VoxelBuffer::view(bytes->data(), bytes->size(), bytes);
  bytes.reset();
  ASSERT_FALSE(alive.expired()) << "the view keeps its owner";
  const VoxelBuffer& read = view;
  EXPECT_TRUE(view.is_view());
  EXPECT_EQ(read.data(), alive.lock()->data());
  EXPECT_EQ(read[2], 3);
  VoxelBuffer copy = view;  // copies of a view share the memory
  EXPECT_EQ(static_cast<const VoxelBuffer&>(copy).data(), read.data());
  copy[0] = 9;  // a write makes the copy its own
  EXPECT_FALSE(copy.is_view());
  EXPECT_EQ(copy[0], 9);
  EXPECT_EQ(read[0], 1) << "a view never writes to the memory it shows";
  view = {};
  copy = {};
  EXPECT_TRUE(alive.expired()) << "the owner goes with the last view";
}

TEST(ArrayVolume, PlacesAndChecksLikeTheReaders) {
  std::vector<int16_t> samples(4 * 3 * 2);
  for (size_t i = 0; i < samples.size(); ++i) samples[i] = int16_t(int(i) * 100 - 1000);
  auto owner = std::make_shared<std::vector<int16_t>>(samples);
  ArrayVolumeParams params;
  params.spacing = {0.5, 1, 2};
  params.first_sample = {10, 20, 30};
  params.source = "samples";
  const Volume v = make_array_volume(
      VoxelBuffer::view(reinterpret_cast<const uint8_t*>(owner->data()), owner->size() * 2, owner), VoxelType::i16,
      {4, 3, 2}, params);
  EXPECT_TRUE(v.voxels.is_view());
  EXPECT_EQ(v.stored_range.min, -1000);
  EXPECT_EQ(v.stored_range.max, 1300);
  EXPECT_EQ(v.origin, glm::dvec3(9.75, 19.5, 29));  // half a voxel before the first sample
  EXPECT_EQ(stored_value(v, 3, 2, 1), 1300);

  const auto error = [&](VoxelBuffer b, VoxelType t, glm::ivec3 dims, ArrayVolumeParams p) {
    try {
      make_array_volume(std::move(b), t, dims, p);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind, ErrorKind::bad_input);
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error(std::vector<uint8_t>(5), VoxelType::u8, {2, 2, 2}, params).find("samples: holds 5 bytes"), std::string::npos);
  ArrayVolumeParams flat = params;
  flat.direction[1] = glm::dvec3(0.0);
  EXPECT_NE(error(std::vector<uint8_t>(8), VoxelType::u8, {2, 2, 2}, flat).find("axis 1"), std::string::npos);
  float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<uint8_t> bad(4);
  std::memcpy(bad.data(), &nan, 4);
  EXPECT_NE(error(bad, VoxelType::f32, {1, 1, 1}, params).find("NaN"), std::string::npos);
  ArrayVolumeParams zero = params;
  zero.rescale_slope = 0;
  EXPECT_NE(error(std::vector<uint8_t>(1), VoxelType::u8, {1, 1, 1}, zero).find("rescale"), std::string::npos);
}

}  // namespace
}  // namespace lamina
