// Phantoms, gradients and histograms against values computed by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "lamina/common/error.h"
#include "lamina/volume/gradient.h"
#include "lamina/volume/histogram.h"
#include "lamina/volume/phantoms.h"

namespace lamina {
namespace {

double ml_formula(glm::dvec3 q, double f_m = 6, double alpha = 0.25) {
  const double pi = std::numbers::pi;
  const double r = std::sqrt(q.x * q.x + q.y * q.y);
  return (1 - std::sin(pi * q.z / 2) + alpha * (1 + std::cos(2 * pi * f_m * std::cos(pi * r / 2)))) / (2 * (1 + alpha));
}

TEST(Phantoms, MarschnerLobbAtKnownSamples) {
  PhantomParams p;
  p.dims = {41, 41, 41};
  const Volume v = make_marschner_lobb(p);
  EXPECT_EQ(v.type, VoxelType::f32);
  EXPECT_EQ(v.dims, glm::ivec3(41));
  // Sample 20 of 41 is the centre (0, 0, 0): r = 0, rho_r = cos(12 pi) = 1 -> (1 + 0.5) / 2.5 = 0.6.
  EXPECT_NEAR(stored_value(v, 20, 20, 20), 0.6, 1e-6);
  // Sample (0, 0, 0) sits at -1 + 1/41 on every axis (cell-centred on [-1, 1]).
  const double c = -1 + 1.0 / 41;
  EXPECT_NEAR(stored_value(v, 0, 0, 0), ml_formula({c, c, c}), 1e-6);
  EXPECT_NEAR(stored_value(v, 40, 3, 17), ml_formula({-c, c + 6.0 / 41, c + 34.0 / 41}), 1e-6);
  // Top corner z -> 1: sin(pi z / 2) -> 1, so the value is small.
  EXPECT_LT(stored_value(v, 20, 20, 40), 0.21);
  EXPECT_GE(v.stored_range.min, 0.0);
  EXPECT_LE(v.stored_range.max, 1.0);
  EXPECT_GT(v.stored_range.max, 0.9);
  EXPECT_LT(v.stored_range.min, 0.05);
}

TEST(Phantoms, BoxBlobShell) {
  PhantomParams p;
  p.dims = {9, 9, 9};
  p.spacing = {2, 2, 2};
  const Volume box = make_constant_box(p, 3.5f);
  EXPECT_EQ(box.stored_range.min, 3.5);
  EXPECT_EQ(box.stored_range.max, 3.5);
  EXPECT_EQ(box.voxels.size(), 9u * 9 * 9 * 4);
  EXPECT_EQ(box.extent(), glm::dvec3(18));

  const Volume blob = make_gaussian_blob(p, 0.15);
  // The centre sample (4, 4, 4) sits exactly at the box centre (9, 9, 9): peak 1.
  EXPECT_NEAR(stored_value(blob, 4, 4, 4), 1.0, 1e-6);
  // One sample over along x is 2 world units away; sigma = 0.15 * 18 = 2.7.
  EXPECT_NEAR(stored_value(blob, 5, 4, 4), std::exp(-4.0 / (2 * 2.7 * 2.7)), 1e-6);

  const Volume shell = make_spherical_shell(p, 0.36, 0.05);
  // Normalised radius of sample (8, 4, 4): 8 / 18 = 0.444.
  EXPECT_NEAR(stored_value(shell, 8, 4, 4), std::exp(-std::pow((8.0 / 18 - 0.36) / 0.05, 2)), 1e-6);
  EXPECT_NEAR(stored_value(shell, 4, 4, 4), std::exp(-std::pow(0.36 / 0.05, 2)), 1e-6);

  EXPECT_EQ(phantom_names().size(), 4u);
  for (const std::string& name : phantom_names()) EXPECT_EQ(make_phantom(name, p).source, name);
  EXPECT_THROW(make_phantom("teapot", p), Error);
}

TEST(Gradient, CentralDifferencesInteriorAndEdge) {
  // s = 2 x^2 + 3 y - z over a 4 x 3 x 3 grid, spacing (0.5, 1, 2), i16 with rescale.
  Volume v;
  v.dims = {4, 3, 3};
  v.spacing = {0.5, 1, 2};
  v.type = VoxelType::i16;
  v.rescale_slope = 0.5;  // data = stored / 2
  v.voxels.resize(4 * 3 * 3 * 2);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) {
        const int16_t s = int16_t(2 * (2 * i * i + 3 * j - k));
        std::memcpy(v.voxels.data() + v.index(i, j, k) * 2, &s, 2);
      }
  update_stored_range(v);
  const std::vector<glm::vec3> g = central_difference_gradients(v);
  ASSERT_EQ(g.size(), 36u);
  // Interior (1, 1, 1): (s(2) - s(0)) / (2 * 0.5) = 8; (3 * 2 - 0) / 2 = 3; (-2 - 0) / 4 = -0.5.
  const glm::vec3 a = g[v.index(1, 1, 1)];
  EXPECT_FLOAT_EQ(a.x, 8.0f);
  EXPECT_FLOAT_EQ(a.y, 3.0f);
  EXPECT_FLOAT_EQ(a.z, -0.5f);
  // Edge (0, 0, 0): clamped neighbours, divisor still 2h: (2 - 0) / 1 = 2; 3 / 2 = 1.5; -1 / 4.
  const glm::vec3 e = g[v.index(0, 0, 0)];
  EXPECT_FLOAT_EQ(e.x, 2.0f);
  EXPECT_FLOAT_EQ(e.y, 1.5f);
  EXPECT_FLOAT_EQ(e.z, -0.25f);
  // Far edge (3, 2, 2): (18 - 8) / 1 = 10; (6 - 3) / 2 = 1.5; (-2 + 1) / 4.
  const glm::vec3 f = g[v.index(3, 2, 2)];
  EXPECT_FLOAT_EQ(f.x, 10.0f);
  EXPECT_FLOAT_EQ(f.y, 1.5f);
  EXPECT_FLOAT_EQ(f.z, -0.25f);
  // Data range [-2, 24]: threshold 1e-6 of it.
  EXPECT_DOUBLE_EQ(gradient_threshold(v), 26e-6);
  PhantomParams p;
  p.dims = {3, 3, 3};
  EXPECT_GT(gradient_threshold(make_constant_box(p)), 0.0);
}

TEST(Histogram, EightBitOneBinPerValue) {
  Volume v;
  v.dims = {5, 1, 1};
  v.type = VoxelType::u8;
  v.voxels = {10, 12, 12, 13, 10};
  v.rescale_slope = 2;
  update_stored_range(v);
  const Histogram h = make_histogram(v);
  ASSERT_EQ(h.counts.size(), 4u);  // stored 10..13
  EXPECT_EQ(h.counts[0], 2u);
  EXPECT_EQ(h.counts[1], 0u);
  EXPECT_EQ(h.counts[2], 2u);
  EXPECT_EQ(h.counts[3], 1u);
  EXPECT_DOUBLE_EQ(h.bin_center(0), 20.0);  // data value of stored 10
  EXPECT_DOUBLE_EQ(h.bin_center(3), 26.0);
  EXPECT_DOUBLE_EQ(h.bin_width(), 2.0);
}

TEST(Histogram, SignedEightBitNegativeSlope) {
  Volume v;
  v.dims = {4, 1, 1};
  v.type = VoxelType::i8;
  v.voxels = {uint8_t(int8_t(-3)), uint8_t(int8_t(-3)), 0, 1};
  v.rescale_slope = -1;
  update_stored_range(v);
  const Histogram h = make_histogram(v);
  ASSERT_EQ(h.counts.size(), 5u);  // stored -3..1 -> data 3..-1, reversed into ascending data order
  EXPECT_DOUBLE_EQ(h.bin_center(0), -1.0);
  EXPECT_EQ(h.counts[0], 1u);  // data -1 (stored 1)
  EXPECT_EQ(h.counts[1], 1u);  // data 0
  EXPECT_EQ(h.counts[4], 2u);  // data 3 (stored -3)
  EXPECT_DOUBLE_EQ(h.bin_center(4), 3.0);
}

TEST(Histogram, FloatBins) {
  PhantomParams p;
  p.dims = {16, 16, 16};
  const Volume v = make_marschner_lobb(p);
  const Histogram h = make_histogram(v, {.bins = 64});
  ASSERT_EQ(h.counts.size(), 64u);
  uint64_t total = 0;
  for (uint64_t c : h.counts) total += c;
  EXPECT_EQ(total, 16u * 16 * 16);
  EXPECT_GT(h.counts.front(), 0u);  // the minimum lands in the first bin
  EXPECT_GT(h.counts.back(), 0u);   // and the maximum in the last
  EXPECT_DOUBLE_EQ(h.range.min, v.stored_range.min);
  EXPECT_DOUBLE_EQ(h.range.max, v.stored_range.max);
  EXPECT_EQ(make_histogram(v).counts.size(), 1024u);
}

}  // namespace
}  // namespace lamina
