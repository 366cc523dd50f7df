// Pre-integration: the fast prefix-sum table against brute-force integration.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "lamina/transfer/preintegration.h"

namespace lamina {
namespace {

// A 256-entry table with a narrow opaque peak, a wide translucent bump and
// changing colours: the kind of TF pre-integration is for.
TransferTable test_table() {
  TransferFunction tf;
  tf.colors = {{0, {0.1, 0.2, 0.9}}, {100, {0.9, 0.6, 0.3}}, {180, {1.0, 1.0, 0.9}}, {255, {0.8, 0.1, 0.1}}};
  tf.opacities = {{0, 0.0}, {40, 0.0}, {90, 0.15}, {130, 0.02}, {170, 0.0}, {175, 0.95}, {180, 0.0}, {255, 0.4}};
  return make_transfer_table(tf, ValueRange{0, 255}, 256, 1.0);
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(Preintegration, FastTableAgreesWithBruteForce) {
  const TransferTable table = test_table();
  const double distance = 1.0;
  auto start = std::chrono::steady_clock::now();
  const PreintegrationTable fast = make_preintegration_table(table, distance);
  const double fast_s = seconds_since(start);
  start = std::chrono::steady_clock::now();
  const PreintegrationTable exact = make_preintegration_table_exact(table, distance, 256);
  const double exact_s = seconds_since(start);
  ASSERT_EQ(fast.size, 256);
  ASSERT_EQ(fast.entries.size(), 256u * 256u);
  ASSERT_EQ(exact.entries.size(), fast.entries.size());
  double max_error = 0, sum_sq = 0, max_alpha_error = 0;
  for (size_t i = 0; i < fast.entries.size(); i++) {
    for (int c = 0; c < 4; c++) {
      const double e = std::abs(double(fast.entries[i][c]) - exact.entries[i][c]);
      max_error = std::max(max_error, e);
      sum_sq += e * e;
    }
    max_alpha_error = std::max(max_alpha_error, std::abs(double(fast.entries[i].w) - exact.entries[i].w));
  }
  const double rms = std::sqrt(sum_sq / (4.0 * double(fast.entries.size())));
  std::cout << "preintegration 256^2, d = 1: fast " << fast_s * 1e3 << " ms, brute force (256 substeps) "
            << exact_s * 1e3 << " ms; fast vs brute force: max " << max_error << ", RMS " << rms
            << ", max alpha error " << max_alpha_error << "\n";
  // Alpha uses the exact mean extinction; only the midpoint sampling of the
  // brute force differs from it.
  EXPECT_LT(max_alpha_error, 2e-3);
  // Colour carries the homogeneous-slab approximation of self-attenuation.
  EXPECT_LT(max_error, 0.02);
  EXPECT_LT(rms, 2e-3);
}

TEST(Preintegration, ConstantSlabsMatchTheClosedForm) {
  const TransferTable table = test_table();
  const double d = 2.5;
  const PreintegrationTable fast = make_preintegration_table(table, d);
  const PreintegrationTable exact = make_preintegration_table_exact(table, d, 64);
  for (int e = 0; e < 256; e++) {
    // C = c (1 - exp(-tau d)), A = 1 - exp(-tau d) for s_f = s_b.
    const glm::vec4 entry = table.entries[size_t(e)];
    const double alpha = 1.0 - std::exp(-double(entry.w) * d);
    for (const PreintegrationTable* pre : {&fast, &exact}) {
      const glm::vec4 p = pre->entries[size_t(e) * 256 + size_t(e)];
      EXPECT_NEAR(p.w, alpha, 1e-6) << e;
      EXPECT_NEAR(p.x, entry.x * alpha, 1e-6) << e;
      EXPECT_NEAR(p.z, entry.z * alpha, 1e-6) << e;
    }
  }
}

TEST(Preintegration, AlphaBoundsAndMonotonicity) {
  const TransferTable table = test_table();
  const PreintegrationTable thin = make_preintegration_table(table, 0.5);
  const PreintegrationTable thick = make_preintegration_table(table, 2.0);
  for (size_t i = 0; i < thin.entries.size(); i++) {
    const glm::vec4 a = thin.entries[i], b = thick.entries[i];
    ASSERT_GE(a.w, 0.0f);
    ASSERT_LE(a.w, 1.0f);
    // A thicker slab absorbs at least as much.
    ASSERT_GE(b.w, a.w - 1e-7f) << i;
    // Premultiplied colour never exceeds alpha (colours are in [0, 1]).
    ASSERT_LE(a.x, a.w + 1e-6f);
    ASSERT_LE(a.y, a.w + 1e-6f);
    ASSERT_LE(a.z, a.w + 1e-6f);
  }
  // Symmetric in alpha: the same slab seen from the other side absorbs the same.
  EXPECT_NEAR(thin.entries[30 * 256 + 200].w, thin.entries[200 * 256 + 30].w, 1e-6);
  // Widening a slab that starts in empty space into the peak raises alpha
  // monotonically until the slab averages over more empty space beyond it.
  for (int back = 41; back <= 90; back++) {
    EXPECT_GT(thin.entries[size_t(back) * 256 + 40].w, thin.entries[size_t(back - 1) * 256 + 40].w) << back;
  }
  // Crossing the needle at 175 from either side is never transparent,
  // although a point sample at both ends (170 and 180) sees zero opacity.
  EXPECT_EQ(table.entries[170].w, 0.0f);
  EXPECT_EQ(table.entries[180].w, 0.0f);
  EXPECT_GT(thin.entries[180 * 256 + 170].w, 0.05f);
  // Completely transparent slabs stay transparent.
  EXPECT_EQ(thin.entries[10 * 256 + 30].w, 0.0f);
  EXPECT_EQ(thin.entries[10 * 256 + 30].x, 0.0f);
}

}  // namespace
}  // namespace lamina
