// Volume basics: types, values, ranges, the NaN policy, geometry checks,
// frames and the voxel hash.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>

#include "lamina/common/error.h"
#include "lamina/volume/sha256.h"
#include "lamina/volume/volume.h"

namespace lamina {
namespace {

Volume volume_of(VoxelType type, glm::ivec3 dims, const std::vector<double>& values) {
  Volume v;
  v.dims = dims;
  v.type = type;
  v.source = "test";
  v.voxels.resize(values.size() * voxel_size(type));
  for (size_t i = 0; i < values.size(); ++i) {
    uint8_t* p = v.voxels.data() + i * voxel_size(type);
    switch (type) {
      case VoxelType::u8: *p = uint8_t(values[i]); break;
      case VoxelType::i8: { int8_t x = int8_t(values[i]); std::memcpy(p, &x, 1); break; }
      case VoxelType::u16: { uint16_t x = uint16_t(values[i]); std::memcpy(p, &x, 2); break; }
      case VoxelType::i16: { int16_t x = int16_t(values[i]); std::memcpy(p, &x, 2); break; }
      case VoxelType::u32: { uint32_t x = uint32_t(values[i]); std::memcpy(p, &x, 4); break; }
      case VoxelType::i32: { int32_t x = int32_t(values[i]); std::memcpy(p, &x, 4); break; }
      case VoxelType::f32: { float x = float(values[i]); std::memcpy(p, &x, 4); break; }
    }
  }
  return v;
}

TEST(Sha256, StandardVectors) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  // 56 bytes: the padding needs a second block.
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Volume, VoxelTypeNamesAndSizes) {
  const VoxelType all[] = {VoxelType::u8, VoxelType::i8, VoxelType::u16, VoxelType::i16,
                           VoxelType::u32, VoxelType::i32, VoxelType::f32};
  const size_t sizes[] = {1, 1, 2, 2, 4, 4, 4};
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(voxel_size(all[i]), sizes[i]);
    EXPECT_EQ(parse_voxel_type(to_string(all[i]), "--type"), all[i]);
  }
  EXPECT_EQ(parse_voxel_type("uint16", "--type"), VoxelType::u16);
  EXPECT_EQ(parse_voxel_type("float", "--type"), VoxelType::f32);
  EXPECT_EQ(parse_voxel_type("int8", "--type"), VoxelType::i8);
  try {
    parse_voxel_type("f64", "--raw-type");
    FAIL() << "f64 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::usage);
    EXPECT_EQ(std::string(e.what()).rfind("--raw-type: ", 0), 0u) << e.what();
  }
}

TEST(Volume, ValuesRangeAndRescale) {
  Volume v = volume_of(VoxelType::i16, {2, 2, 1}, {-300, 5, 1200, 7});
  update_stored_range(v);
  EXPECT_EQ(v.stored_range.min, -300);
  EXPECT_EQ(v.stored_range.max, 1200);
  EXPECT_EQ(stored_value(v, 0, 1, 0), 1200);
  v.rescale_slope = -2;
  v.rescale_intercept = 10;
  EXPECT_EQ(data_value(v, 0, 0, 0), 610);
  const ValueRange r = data_range(v);  // a negative slope swaps the ends
  EXPECT_EQ(r.min, -2390);
  EXPECT_EQ(r.max, 610);
  const std::vector<float> values = data_values(v);
  ASSERT_EQ(values.size(), 4u);
  EXPECT_EQ(values[1], 0.0f);
  EXPECT_EQ(values[3], -4.0f);

  Volume u = volume_of(VoxelType::u32, {3, 1, 1}, {4000000000.0, 1, 77});
  update_stored_range(u);
  EXPECT_EQ(u.stored_range.max, 4000000000.0);
  EXPECT_EQ(u.stored_range.min, 1);
  Volume s = volume_of(VoxelType::i8, {2, 1, 1}, {-128, 127});
  update_stored_range(s);
  EXPECT_EQ(s.stored_range.min, -128);
  EXPECT_EQ(s.stored_range.max, 127);
}

TEST(Volume, NonFiniteFloatVoxelsAreRejected) {
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    Volume v = volume_of(VoxelType::f32, {3, 1, 1}, {0.5, bad, 1.0});
    v.source = "blob.vti";
    try {
      update_stored_range(v);
      FAIL() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind, ErrorKind::bad_input);
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("blob.vti: voxel 1 is ", 0), 0u) << m;
    }
  }
}

bool geometry_ok(glm::i64vec3 dims, glm::dvec3 spacing, VoxelType type, uint64_t max_bytes = kMaxVolumeBytes) {
  try {
    check_geometry("g.nrrd", dims, spacing, type, max_bytes);
    return true;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::bad_input);
    EXPECT_EQ(std::string(e.what()).rfind("g.nrrd: ", 0), 0u);
    return false;
  }
}

TEST(Volume, CheckGeometry) {
  EXPECT_TRUE(geometry_ok({64, 64, 93}, {3.2, 3.2, 1.5}, VoxelType::i16));
  EXPECT_FALSE(geometry_ok({0, 4, 4}, {1, 1, 1}, VoxelType::u8));
  EXPECT_FALSE(geometry_ok({4, -4, 4}, {1, 1, 1}, VoxelType::u8));
  EXPECT_FALSE(geometry_ok({4, 4, 4}, {1, 0, 1}, VoxelType::u8));
  EXPECT_FALSE(geometry_ok({4, 4, 4}, {1, 1, -2}, VoxelType::u8));
  EXPECT_FALSE(geometry_ok({4, 4, 4}, {std::nan(""), 1, 1}, VoxelType::u8));
  EXPECT_FALSE(geometry_ok({4, 4, 4}, {1, std::numeric_limits<double>::infinity(), 1}, VoxelType::u8));
  // Counts whose product (or byte size) wraps 64 bits must not slip through.
  EXPECT_FALSE(geometry_ok({int64_t(1) << 31, int64_t(1) << 31, int64_t(1) << 31}, {1, 1, 1}, VoxelType::u8));
  EXPECT_FALSE(geometry_ok({2147483647, 2147483647, 2147483647}, {1, 1, 1}, VoxelType::f32));
  // 2^21 * 2^21 * 2^20 = 2^62 voxels of 4 bytes = 2^64 bytes: only the byte count overflows.
  EXPECT_FALSE(geometry_ok({int64_t(1) << 21, int64_t(1) << 21, int64_t(1) << 20}, {1, 1, 1}, VoxelType::f32,
                           std::numeric_limits<uint64_t>::max()));
  EXPECT_FALSE(geometry_ok({int64_t(1) << 32, 1, 1}, {1, 1, 1}, VoxelType::u8));  // beyond int dims
  // The byte limit: exactly at it passes, one voxel more fails.
  EXPECT_TRUE(geometry_ok({1000, 1, 1}, {1, 1, 1}, VoxelType::u16, 2000));
  EXPECT_FALSE(geometry_ok({1001, 1, 1}, {1, 1, 1}, VoxelType::u16, 2000));
  EXPECT_FALSE(geometry_ok({4096, 4096, 1025}, {1, 1, 1}, VoxelType::u8));  // above 16 GiB
}

TEST(Volume, FramesAndBounds) {
  Volume v;
  v.dims = {10, 20, 30};
  v.spacing = {1, 0.5, 2};
  v.origin = {5, -3, 1};
  // A rotation of 90 degrees about +z: i -> +y, j -> -x.
  v.direction = glm::dmat3(glm::rotate(glm::dmat4(1.0), glm::radians(90.0), glm::dvec3(0, 0, 1)));
  const glm::dvec3 local(2, 4, 6);
  const glm::dvec3 world = volume_to_world(v, local);
  EXPECT_NEAR(world.x, 5 - 4, 1e-12);
  EXPECT_NEAR(world.y, -3 + 2, 1e-12);
  EXPECT_NEAR(world.z, 1 + 6, 1e-12);
  const glm::dvec3 back = world_to_volume(v, world);
  EXPECT_NEAR(glm::length(back - local), 0.0, 1e-12);
  // Extent (10, 10, 60): x spans [5 - 10, 5], y spans [-3, 7].
  const Box b = world_bounds(v);
  EXPECT_NEAR(b.min.x, -5, 1e-12);
  EXPECT_NEAR(b.max.x, 5, 1e-12);
  EXPECT_NEAR(b.min.y, -3, 1e-12);
  EXPECT_NEAR(b.max.y, 7, 1e-12);
  EXPECT_NEAR(b.min.z, 1, 1e-12);
  EXPECT_NEAR(b.max.z, 61, 1e-12);
}

TEST(Volume, VoxelHashIsOfTheStoredBytes) {
  Volume v = volume_of(VoxelType::u8, {3, 1, 1}, {'a', 'b', 'c'});
  EXPECT_EQ(voxel_sha256(v), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

}  // namespace
}  // namespace lamina
