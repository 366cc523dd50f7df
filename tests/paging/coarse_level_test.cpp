// The coarse level against a direct computation of its box filter, its
// placement (same world box, samples at the centre of what they average),
// and its progress reports.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "lamina/common/error.h"
#include "lamina/paging/coarse_level.h"
#include "lamina/paging/page_fill.h"
#include "paging/random_volume.h"

namespace lamina {
namespace {

using test::random_volume;

CoarseLevelParams with_factor(int factor) {
  CoarseLevelParams params;
  params.factor = factor;
  return params;
}

// Length of [a0, a1] inside [b0, b1].
double overlap(double a0, double a1, double b0, double b1) { return std::max(0.0, std::min(a1, b1) - std::max(a0, b0)); }

// The coarse sample (I, J, K) computed directly in the volume's frame: the
// mean of the fine volume's nearest-sample reconstruction over the coarse
// cell, every fine cell weighed by the volume it shares with it.
double direct_coarse_value(const Volume& fine, const Volume& coarse, const glm::ivec3& c) {
  const glm::dvec3 lo = glm::dvec3(c) * coarse.spacing, hi = lo + coarse.spacing;
  double sum = 0;
  for (int k = 0; k < fine.dims.z; ++k) {
    const double wz = overlap(k * fine.spacing.z, (k + 1) * fine.spacing.z, lo.z, hi.z);
    if (wz == 0) continue;
    for (int j = 0; j < fine.dims.y; ++j) {
      const double wy = overlap(j * fine.spacing.y, (j + 1) * fine.spacing.y, lo.y, hi.y);
      if (wy == 0) continue;
      for (int i = 0; i < fine.dims.x; ++i) {
        const double wx = overlap(i * fine.spacing.x, (i + 1) * fine.spacing.x, lo.x, hi.x);
        if (wx > 0) sum += wx * wy * wz * stored_value(fine, i, j, k);
      }
    }
  }
  return sum / (coarse.spacing.x * coarse.spacing.y * coarse.spacing.z);
}

TEST(CoarseLevel, IsTheBoxFilteredAverageWhetherOrNotTheFactorDividesTheDims) {
  for (VoxelType type : {VoxelType::u8, VoxelType::i16, VoxelType::f32})
    for (int factor : {2, 4}) {
      // 45 x 38 x 29: no axis divides by 4, x and z not by 2.
      const Volume fine = random_volume(type, {45, 38, 29}, uint32_t(factor) + 7u * uint32_t(type));
      const Volume coarse = make_coarse_level(fine, with_factor(factor));
      ASSERT_EQ(coarse.dims, coarse_level_dims(fine.dims, factor));
      EXPECT_EQ(coarse.dims, glm::ivec3((45 + factor - 1) / factor, (38 + factor - 1) / factor, (29 + factor - 1) / factor));
      EXPECT_EQ(coarse.type, fine.type);
      // Integers are rounded to the nearest: half a step at most.
      const double tolerance = type == VoxelType::f32 ? 1e-5 : 0.5 + 1e-9;
      double worst = 0;
      for (int k = 0; k < coarse.dims.z; ++k)
        for (int j = 0; j < coarse.dims.y; ++j)
          for (int i = 0; i < coarse.dims.x; ++i)
            worst = std::max(worst, std::abs(stored_value(coarse, i, j, k) - direct_coarse_value(fine, coarse, {i, j, k})));
      EXPECT_LE(worst, tolerance) << to_string(type) << " factor " << factor;
    }
}

TEST(CoarseLevel, KeepsTheWorldBoxAndPutsEachSampleAtTheCentreOfItsFineSamples) {
  Volume fine = random_volume(VoxelType::f32, {16, 12, 8}, 3);
  fine.direction = glm::dmat3(glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1));
  for (int factor : {2, 4}) {
    const Volume coarse = make_coarse_level(fine, with_factor(factor));
    EXPECT_EQ(coarse.dims, fine.dims / factor);
    EXPECT_EQ(coarse.origin, fine.origin);
    EXPECT_EQ(coarse.direction, fine.direction);
    EXPECT_EQ(coarse.spacing, fine.spacing * double(factor));
    const Box a = world_bounds(fine), b = world_bounds(coarse);
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(a.min[axis], b.min[axis], 1e-12);
      EXPECT_NEAR(a.max[axis], b.max[axis], 1e-12);
    }
    // Coarse sample (1, 2, 1) averages fine samples [f, 2f) x [2f, 3f) x [f, 2f):
    // their mean value, at the mean of their world positions.
    const glm::ivec3 c{1, 2, 1};
    glm::dvec3 centre(0.0);
    double mean = 0;
    const int n = factor * factor * factor;
    for (int k = 0; k < factor; ++k)
      for (int j = 0; j < factor; ++j)
        for (int i = 0; i < factor; ++i) {
          const glm::ivec3 s = c * factor + glm::ivec3(i, j, k);
          centre += volume_to_world(fine, (glm::dvec3(s) + 0.5) * fine.spacing) / double(n);
          mean += stored_value(fine, s.x, s.y, s.z) / n;
        }
    const glm::dvec3 at = volume_to_world(coarse, (glm::dvec3(c) + 0.5) * coarse.spacing);
    for (int axis = 0; axis < 3; ++axis) EXPECT_NEAR(at[axis], centre[axis], 1e-12);
    EXPECT_NEAR(stored_value(coarse, c.x, c.y, c.z), mean, 1e-5);
  }
}

TEST(CoarseLevel, ARegionIsThoseSamplesOfTheWholeLevelAndSitsWhereTheyDo) {
  for (VoxelType type : {VoxelType::u8, VoxelType::f32})
    for (int factor : {2, 4}) {
      const Volume fine = random_volume(type, {45, 38, 29}, 3u + uint32_t(factor));
      const Volume whole = make_coarse_level(fine, with_factor(factor));
      // An inner box, one touching the far corner, and the whole level.
      for (const auto& [first, dims] : {std::pair{glm::ivec3(2, 1, 3), glm::ivec3(5, 4, 2)},
                                        std::pair{whole.dims - glm::ivec3(3), glm::ivec3(3)},
                                        std::pair{glm::ivec3(0), whole.dims}}) {
        const Volume part = make_coarse_region(fine, with_factor(factor), first, dims);
        ASSERT_EQ(part.dims, dims);
        EXPECT_EQ(part.spacing, whole.spacing);
        EXPECT_EQ(part.stored_range.min, fine.stored_range.min);
        EXPECT_EQ(part.stored_range.max, fine.stored_range.max);
        const glm::dvec3 expected = volume_to_world(whole, glm::dvec3(first) * whole.spacing);
        const glm::dvec3 at = volume_to_world(part, glm::dvec3(0));
        for (int axis = 0; axis < 3; ++axis) EXPECT_NEAR(at[axis], expected[axis], 1e-12);
        for (int k = 0; k < dims.z; ++k)
          for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i)
              ASSERT_EQ(stored_value(part, i, j, k), stored_value(whole, first.x + i, first.y + j, first.z + k))
                  << "factor " << factor << " at " << i << " " << j << " " << k;
      }
      EXPECT_THROW(make_coarse_region(fine, with_factor(factor), glm::ivec3(1), whole.dims), Error);
    }
}

TEST(CoarseLevel, ReadsAViewOfTheVoxelsWithoutCopyingThem) {
  const Volume owned = random_volume(VoxelType::u16, {20, 9, 11}, 5);
  auto bytes = std::make_shared<std::vector<uint8_t>>(owned.voxels.begin(), owned.voxels.end());
  Volume viewed = owned;
  viewed.voxels = VoxelBuffer::view(bytes->data(), bytes->size(), bytes);
  const Volume a = make_coarse_level(owned, with_factor(2));
  const Volume& view = viewed;
  const Volume b = make_coarse_level(view, with_factor(2));
  EXPECT_TRUE(view.voxels.is_view());
  EXPECT_TRUE(a.voxels == b.voxels);
  EXPECT_EQ(a.stored_range.min, owned.stored_range.min);
  EXPECT_EQ(a.stored_range.max, owned.stored_range.max);
}

TEST(CoarseLevel, ReportsMonotonicProgressFromZeroToOne) {
  const Volume fine = random_volume(VoxelType::u8, {40, 30, 37}, 9);
  std::vector<double> seen;
  CoarseLevelParams params = with_factor(2);
  params.progress = [&](std::string_view phase, double fraction) {
    EXPECT_EQ(phase, "coarse level");
    seen.push_back(fraction);
  };
  make_coarse_level(fine, params);
  ASSERT_GE(seen.size(), 3u);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GT(seen[i], seen[i - 1]);

  // The brick-range pass reports the same way.
  seen.clear();
  volume_brick_ranges(make_brick_grid(fine.dims, fine.spacing, 8), fine, [&](std::string_view phase, double f) {
    EXPECT_EQ(phase, "brick ranges");
    seen.push_back(f);
  });
  ASSERT_GE(seen.size(), 2u);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GT(seen[i], seen[i - 1]);
}

TEST(CoarseLevel, FactorFollowsTheSize) {
  EXPECT_EQ(coarse_level_factor({256, 256, 256}), 1);   // 2^24 voxels: drawn whole
  EXPECT_EQ(coarse_level_factor({512, 512, 512}), 2);   // 256^3
  EXPECT_EQ(coarse_level_factor({1024, 1024, 1024}), 4);
  EXPECT_EQ(coarse_level_factor({2304, 2304, 64}), 4);
  EXPECT_EQ(coarse_level_factor({4096, 4096, 2048}), 16);
}

TEST(CoarseLevel, RejectsABufferThatDoesNotMatchItsDims) {
  Volume v = random_volume(VoxelType::u8, {4, 4, 4}, 1);
  v.voxels.resize(10);
  EXPECT_THROW(make_coarse_level(v, with_factor(2)), Error);
  EXPECT_THROW(make_coarse_level(random_volume(VoxelType::u8, {4, 4, 4}, 1), with_factor(1)), Error);
}

}  // namespace
}  // namespace lamina
