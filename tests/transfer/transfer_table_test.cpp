// The lookup table: alignment for 8-bit data, the size choice for wider data,
// extinction in .a, and the conservative empty-space queries.
#include <gtest/gtest.h>

#include <cmath>

#include "lamina/transfer/transfer_table.h"

namespace lamina {
namespace {

Volume volume_of(VoxelType type, double lo, double hi) {
  Volume v;
  v.dims = {2, 1, 1};
  v.type = type;
  v.spacing = {0.5, 1, 1};
  v.stored_range = {lo, hi};
  return v;
}

TransferFunction ramp(double x0, double x1) {
  TransferFunction tf;
  tf.colors = {{x0, glm::dvec3(0.0)}, {x1, glm::dvec3(1.0)}};
  tf.opacities = {{x0, 0.0}, {x1, 0.5}};
  return tf;
}

TEST(TransferTable, EightBitEntriesSitOnStoredValues) {
  // A TF with kinks at odd values: entry e must hold exactly the TF at value e.
  TransferFunction tf;
  tf.colors = {{0, {0, 0, 0}}, {37, {1, 0, 0}}, {38, {0, 1, 0}}, {255, {0, 0, 1}}};
  tf.opacities = {{0, 0.0}, {100, 0.0}, {101, 0.9}, {102, 0.0}, {255, 0.3}};
  const Volume v = volume_of(VoxelType::u8, 3, 200);  // the stored range does not matter
  EXPECT_EQ(transfer_table_size(tf, v), 256);
  const TransferTable table = make_transfer_table(tf, v);
  ASSERT_EQ(table.size(), 256);
  EXPECT_DOUBLE_EQ(table.range.min, 0);
  EXPECT_DOUBLE_EQ(table.range.max, 255);
  EXPECT_DOUBLE_EQ(table.unit_distance, 0.5);  // the smallest spacing
  for (int e = 0; e < 256; e++) {
    const glm::dvec3 c = color_at(tf, e);
    EXPECT_FLOAT_EQ(table.entries[size_t(e)].x, float(c.x)) << e;
    EXPECT_FLOAT_EQ(table.entries[size_t(e)].y, float(c.y)) << e;
    EXPECT_FLOAT_EQ(table.entries[size_t(e)].w, float(extinction(opacity_at(tf, e), 0.5))) << e;
  }
  // The needle at 101 is caught exactly, its neighbours are clear.
  EXPECT_FLOAT_EQ(table.entries[101].w, float(-std::log(0.1) / 0.5));
  EXPECT_EQ(table.entries[100].w, 0.0f);
  EXPECT_EQ(table.entries[102].w, 0.0f);
}

TEST(TransferTable, EightBitWithRescaleFollowsTheDataValues) {
  // NIfTI-style slope 2, intercept -10: entry e is the data value 2 e - 10.
  Volume v = volume_of(VoxelType::u8, 0, 255);
  v.rescale_slope = 2.0;
  v.rescale_intercept = -10.0;
  const TransferFunction tf = ramp(-10, 500);
  const TransferTable table = make_transfer_table(tf, v);
  ASSERT_EQ(table.size(), 256);
  EXPECT_DOUBLE_EQ(table.range.min, -10);
  EXPECT_DOUBLE_EQ(table.range.max, 500);
  EXPECT_FLOAT_EQ(table.entries[128].x, float(color_at(tf, 2 * 128 - 10).x));
}

TEST(TransferTable, WideDataSizeFollowsTheNarrowestFeature) {
  // i16 data 0..4000; 4 steps across the narrowest segment:
  // size = ceil(4 * range / gap) + 1, clamped to [1024, 16384].
  const Volume v = volume_of(VoxelType::i16, 0, 4000);
  EXPECT_EQ(transfer_table_size(ramp(0, 4000), v), 1024);  // one wide feature: the floor
  TransferFunction tf = ramp(0, 4000);
  tf.opacities = {{0, 0.0}, {1000, 0.0}, {1002, 1.0}, {4000, 1.0}};  // a 2-unit edge
  EXPECT_EQ(transfer_table_size(tf, v), 8001);
  tf.opacities = {{0, 0.0}, {1000, 0.0}, {1000.5, 1.0}, {4000, 1.0}};  // 0.5 units: the ceiling
  EXPECT_EQ(transfer_table_size(tf, v), 16384);
  // A feature outside the data range does not count.
  tf.opacities = {{-500, 0.0}, {-499, 1.0}, {4000, 1.0}};
  EXPECT_EQ(transfer_table_size(tf, v), 1024);
  // Sharpness narrows a segment: gap 10 with sharpness 0.5 counts as 5.
  tf.opacities = {{0, 0.0}, {1000, 0.0, 0.5, 0.5}, {1010, 1.0}, {4000, 1.0}};
  EXPECT_EQ(transfer_table_size(tf, v), 3201);
  // A step (sharpness 1) and a discontinuity (equal x) cannot be resolved: ignored.
  tf.opacities = {{0, 0.0}, {1000, 0.0, 0.5, 1.0}, {1001, 1.0}, {2000, 1.0}, {2000, 0.0}, {4000, 0.0}};
  EXPECT_EQ(transfer_table_size(tf, v), 1024);
}

TEST(TransferTable, FloatDataSizeAndPlacement) {
  const Volume v = volume_of(VoxelType::f32, 0, 1);
  TransferFunction tf = ramp(0, 1);
  tf.opacities = {{0, 0.0}, {0.5, 0.0}, {0.501, 1.0}, {1, 1.0}};
  EXPECT_EQ(transfer_table_size(tf, v), 4001);
  const TransferTable table = make_transfer_table(tf, v);
  ASSERT_EQ(table.size(), 4001);
  // Entry e at x = e / 4000.
  EXPECT_FLOAT_EQ(table.entries[2002].w, float(extinction(opacity_at(tf, 2002 / 4000.0), 0.5)));
}

TEST(TransferTable, OpacityPrefixIsConservative) {
  // Opacity non-zero only on (100, 110) of 0..255 (8-bit: entry e = value e).
  TransferFunction tf;
  tf.colors = {{0, glm::dvec3(1.0)}, {255, glm::dvec3(1.0)}};
  tf.opacities = {{0, 0.0}, {100, 0.0}, {105, 0.5}, {110, 0.0}, {255, 0.0}};
  const TransferTable table = make_transfer_table(tf, volume_of(VoxelType::u8, 0, 255));
  const OpacityPrefix prefix = make_opacity_prefix(table);
  ASSERT_EQ(prefix.nonzero_prefix.size(), 257u);
  EXPECT_EQ(prefix.nonzero_prefix.back(), 9u);  // entries 101..109
  EXPECT_TRUE(is_transparent(prefix, 0, 99));
  EXPECT_TRUE(is_transparent(prefix, 0, 100));     // entry 100 is zero, 101 is beyond reach
  EXPECT_FALSE(is_transparent(prefix, 0, 100.01)); // the filter already blends in entry 101
  EXPECT_FALSE(is_transparent(prefix, 105, 105));
  EXPECT_FALSE(is_transparent(prefix, 109.99, 200));
  EXPECT_TRUE(is_transparent(prefix, 110, 255));
  EXPECT_FALSE(is_transparent(prefix, 200, 50));   // reversed bounds are swapped
  EXPECT_TRUE(is_transparent(prefix, -1e9, -5));   // below the table: the first entry
  EXPECT_FALSE(is_transparent(prefix, NAN, 5));
  // Every query agrees with a brute-force scan of the filtered table.
  for (double lo = 95; lo < 115; lo += 0.25) {
    for (double hi = lo; hi < 116; hi += 0.25) {
      bool clear = true;
      for (double x = lo; x <= hi; x += 0.005) {
        const double u = x, f = u - std::floor(u);
        const size_t e = size_t(std::floor(u));
        if ((1 - f) * table.entries[e].w + f * table.entries[std::min<size_t>(e + 1, 255)].w > 0) clear = false;
      }
      if (!clear) {
        EXPECT_FALSE(is_transparent(prefix, lo, hi)) << lo << " " << hi;
      }
    }
  }
}

// A Step colour map over u16 data, its jumps between entries and, on 8-bit
// data, on entries: the table reads every value's own step colour, and the
// opacity ramp linearly, except within float rounding of a jump.
TEST(TransferTable, JumpsStayJumps) {
  TransferFunction tf;
  tf.color_space = ColorSpace::step;
  tf.colors = {{0, {1, 0, 0}}, {100.3, {0, 1, 0}}, {170, {0, 0, 1}}, {255, {1, 1, 0}}};
  tf.opacities = {{0, 0.0}, {255, 0.8}};
  const std::vector<double> jumps = transfer_jumps(tf, {0, 255});
  ASSERT_EQ(jumps, (std::vector<double>{0, 100.3, 170}));
  for (const VoxelType type : {VoxelType::u16, VoxelType::u8}) {
    const TransferTable table = make_transfer_table(tf, volume_of(type, 0, 255));
    ASSERT_TRUE(table.has_jumps());
    ASSERT_EQ(table.cells.size(), size_t(table.size() - 1));
    double worst_color = 0, worst_opacity = 0;
    for (double x = 0; x <= 255; x += 0.0625) {
      const glm::vec4 entry = table_entry(table, x);
      const glm::dvec3 d = glm::abs(glm::dvec3(entry) - color_at(tf, x));
      worst_color = std::max({worst_color, d.x, d.y, d.z});
      worst_opacity = std::max(worst_opacity, std::abs(entry.w - extinction(opacity_at(tf, x), table.unit_distance)));
    }
    EXPECT_LE(worst_color, 1e-6) << to_string(type);
    // The extinction is linear in the table, not the opacity: within the usual table error.
    EXPECT_LE(worst_opacity, 0.05) << to_string(type);
    // 170 is an entry of the 8-bit table: the value there is its own step's,
    // just above it the next one's, just below the same.
    EXPECT_EQ(glm::vec3(table_entry(table, 170)), glm::vec3(0, 0, 1)) << to_string(type);
    EXPECT_EQ(glm::vec3(table_entry(table, 170.001)), glm::vec3(1, 1, 0)) << to_string(type);
    EXPECT_EQ(glm::vec3(table_entry(table, 169.999)), glm::vec3(0, 0, 1)) << to_string(type);
  }
  // Without jumps there are no cells, and a linear map gives none.
  EXPECT_FALSE(make_transfer_table(ramp(0, 255), volume_of(VoxelType::u8, 0, 255)).has_jumps());
  EXPECT_TRUE(transfer_jumps(ramp(0, 255), {0, 255}).empty());
}

// Jumps closer than the usual table step make the table longer.
TEST(TransferTable, CloseJumpsLengthenTheTable) {
  TransferFunction tf;
  tf.color_space = ColorSpace::step;
  tf.colors = {{0, {1, 0, 0}}, {0.5, {0, 1, 0}}, {0.7, {0, 0, 1}}, {1000, {1, 1, 0}}};
  tf.opacities = {{0, 0.5}, {1000, 0.5}};
  const int size = transfer_table_size(tf, volume_of(VoxelType::f32, 0, 1000));
  EXPECT_GE(size, 2 * 1000 / 0.2);
  EXPECT_LE(size, 16384);
  const TransferTable table = make_transfer_table(tf, volume_of(VoxelType::f32, 0, 1000));
  EXPECT_EQ(glm::vec3(table_entry(table, 0.45)), glm::vec3(0, 1, 0));
  EXPECT_EQ(glm::vec3(table_entry(table, 0.6)), glm::vec3(0, 0, 1));
  EXPECT_EQ(glm::vec3(table_entry(table, 0.75)), glm::vec3(1, 1, 0));
}

}  // namespace
}  // namespace lamina
