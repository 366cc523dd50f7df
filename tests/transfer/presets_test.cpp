// Built-in presets scaled to the volume, and what --tf accepts.
#include <gtest/gtest.h>

#include <cstring>

#include "lamina/common/error.h"
#include "support/test_support.h"
#include "lamina/transfer/transfer_function.h"

namespace lamina {
namespace {

// A volume whose data range is lo..hi (voxels only where a test needs them).
Volume volume_of(VoxelType type, double lo, double hi) {
  Volume v;
  v.dims = {1, 1, 1};
  v.type = type;
  v.stored_range = {lo, hi};
  return v;
}

void expect_valid(const TransferFunction& tf) {
  ASSERT_FALSE(tf.colors.empty());
  ASSERT_FALSE(tf.opacities.empty());
  for (size_t i = 1; i < tf.opacities.size(); i++) EXPECT_LE(tf.opacities[i - 1].x, tf.opacities[i].x) << tf.name;
  for (const OpacityPoint& p : tf.opacities) {
    EXPECT_GE(p.alpha, 0.0);
    EXPECT_LE(p.alpha, 1.0);
  }
  // Whatever it is, it survives its own file format.
  const TransferFunction back = parse_transfer_function(to_json(tf), tf.name);
  EXPECT_EQ(back.opacities.size(), tf.opacities.size());
}

TEST(Presets, AllNamedPresetsExistForEveryKindOfVolume) {
  const std::vector<std::string> names = preset_names();
  for (const char* required : {"default", "grayscale", "ct-skin-bone", "ct-bone", "mri"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  }
  for (const Volume& v : {volume_of(VoxelType::i16, 0, 3926), volume_of(VoxelType::u8, 0, 255),
                          volume_of(VoxelType::f32, -1, 1), volume_of(VoxelType::f32, 5, 5)}) {
    for (const std::string& name : names) {
      const std::optional<TransferFunction> tf = make_preset(name, v);
      ASSERT_TRUE(tf.has_value()) << name;
      EXPECT_EQ(tf->name, name);
      expect_valid(*tf);
    }
  }
  EXPECT_FALSE(make_preset("no-such-preset", volume_of(VoxelType::u8, 0, 255)).has_value());
}

TEST(Presets, CtSkinBoneOnTheHeadsUnits) {
  // headsq: air ~100, skin boundary ~500, soft tissue ~1070, bone from 1150.
  const Volume head = volume_of(VoxelType::i16, 0, 3926);
  const TransferFunction tf = *make_preset("ct-skin-bone", head);
  EXPECT_EQ(opacity_at(tf, 100), 0.0);
  EXPECT_GT(opacity_at(tf, 550), 0.05);   // skin: visible ...
  EXPECT_LT(opacity_at(tf, 550), 0.2);    // ... but translucent
  EXPECT_EQ(opacity_at(tf, 1070), 0.0);   // soft tissue does not fog the head
  EXPECT_GE(opacity_at(tf, 1600), 0.85);  // bone nearly opaque ...
  const glm::dvec3 bone = color_at(tf, 1600);
  EXPECT_GT(std::min({bone.x, bone.y, bone.z}), 0.9);  // ... and white-ish
  const glm::dvec3 skin = color_at(tf, 550);
  EXPECT_GT(skin.x, skin.z + 0.2);  // skin warm
  // The default for CT data is this preset.
  EXPECT_EQ(opacity_at(*make_preset("default", head), 1600), opacity_at(tf, 1600));
}

TEST(Presets, CtPresetsScaleToOtherAxes) {
  // Signed Hounsfield data: the same landmarks 1024 lower.
  const TransferFunction hu = *make_preset("ct-bone", volume_of(VoxelType::i16, -1024, 3071));
  EXPECT_NEAR(opacity_at(hu, 1500 - 1024), 0.92, 1e-12);
  EXPECT_EQ(opacity_at(hu, 1000 - 1024), 0.0);
  // 8-bit data: the 12-bit axis stretched over 0..255.
  const TransferFunction u8 = *make_preset("ct-bone", volume_of(VoxelType::u8, 0, 255));
  EXPECT_NEAR(opacity_at(u8, 1500 * 255.0 / 4095.0), 0.92, 1e-12);
  EXPECT_EQ(opacity_at(u8, 60), 0.0);
}

TEST(Presets, NormalisedPresetsFollowTheDataRange) {
  const Volume v = volume_of(VoxelType::f32, 2, 4);
  const TransferFunction gray = *make_preset("grayscale", v);
  EXPECT_DOUBLE_EQ(opacity_at(gray, 3), 0.5);
  EXPECT_DOUBLE_EQ(color_at(gray, 3).y, 0.5);
  EXPECT_DOUBLE_EQ(opacity_at(gray, 2), 0.0);
  EXPECT_DOUBLE_EQ(opacity_at(gray, 4), 1.0);
  const TransferFunction mri = *make_preset("mri", v);
  EXPECT_EQ(opacity_at(mri, 2.1), 0.0);  // background (lowest 6%) clear
  EXPECT_GT(opacity_at(mri, 3.9), opacity_at(mri, 3.0));
}

TEST(Presets, ResolveAcceptsNamesFilesAndAuto) {
  Volume v = volume_of(VoxelType::i16, 0, 3926);
  EXPECT_EQ(resolve_transfer_function("", v).name, "default");
  EXPECT_EQ(resolve_transfer_function("ct-bone", v).name, "ct-bone");
  // A file.
  const std::string dir = test::scratch_dir("transfer-resolve");
  TransferFunction saved = *make_preset("grayscale", v);
  saved.name = "from a file";
  save_transfer_function(dir + "/mine.json", saved);
  EXPECT_EQ(resolve_transfer_function(dir + "/mine.json", v).name, "from a file");
  // "auto" classifies the histogram: two materials, 0 and 1000.
  v.dims = {8, 8, 8};
  v.voxels.resize(size_t(v.voxel_count()) * 2);
  for (int64_t i = 0; i < v.voxel_count(); i++) {
    const int16_t value = i % 3 == 0 ? int16_t(1000 + i % 7) : int16_t(i % 5);
    std::memcpy(&v.voxels[size_t(i) * 2], &value, 2);
  }
  update_stored_range(v);
  const TransferFunction automatic = resolve_transfer_function("auto", v);
  EXPECT_EQ(automatic.name, "auto");
  EXPECT_EQ(opacity_at(automatic, 2), 0.0);
  EXPECT_GT(opacity_at(automatic, 1003), 0.5);
  // Neither a file nor a preset: a bad-input error that lists the presets.
  try {
    resolve_transfer_function("bone-please", v);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.kind, ErrorKind::bad_input);
    EXPECT_EQ(message.rfind("bone-please: ", 0), 0u) << message;
    EXPECT_NE(message.find("ct-skin-bone"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace lamina
