// Transfer-function evaluation: VTK's own values (tf_vectors.json), hand
// computed midpoint/sharpness shaping and colour-space interpolation, and the
// ParaView preset reader and writer.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lamina/common/error.h"
#include "support/test_support.h"
#include "lamina/transfer/transfer_function.h"

namespace lamina {
namespace {

// One opacity segment from 0 (alpha 0) to 100 (alpha 1) with the given shaping.
TransferFunction one_segment(double midpoint, double sharpness) {
  TransferFunction tf;
  tf.opacities = {{0, 0.0, midpoint, sharpness}, {100, 1.0, 0.5, 0.0}};
  tf.colors = {{0, glm::dvec3(0.0)}, {100, glm::dvec3(1.0)}};
  return tf;
}

struct VectorCounts {
  int opacity_cases = 0, color_cases = 0, values = 0;
  double worst = 0;
};

// Every case of a conformance-vector file (the format of data/tf_vectors.json).
VectorCounts check_vectors(const std::string& path) {
  const nlohmann::json vectors = nlohmann::json::parse(test::read_text(path));
  VectorCounts n;
  for (const nlohmann::json& c : vectors.at("cases")) {
    const std::string name = c.at("name").get<std::string>();
    // Each case is a preset on its own; complete it with a flat partner list
    // so the strict parser accepts it.
    nlohmann::json preset = c;
    if (!preset.contains("RGBPoints")) preset["RGBPoints"] = {0, 1, 1, 1};
    if (!preset.contains("Points")) preset["Points"] = {0, 1, 0.5, 0};
    // The vectors come from a bare vtkColorTransferFunction, whose HSVWrap
    // defaults to on (ParaView's presets default to off).
    if (!preset.contains("HSVWrap")) preset["HSVWrap"] = true;
    const TransferFunction tf = parse_transfer_function(preset.dump(), name);
    const std::vector<double> xs = c.at("x").get<std::vector<double>>();
    if (c.contains("opacity")) {
      n.opacity_cases++;
      const std::vector<double> expected = c.at("opacity").get<std::vector<double>>();
      EXPECT_EQ(xs.size(), expected.size()) << name;
      for (size_t i = 0; i < std::min(xs.size(), expected.size()); i++) {
        const double got = opacity_at(tf, xs[i]);
        n.worst = std::max(n.worst, std::abs(got - expected[i]));
        EXPECT_NEAR(got, expected[i], 1e-6) << name << " at x = " << xs[i];
        n.values++;
      }
    }
    if (c.contains("rgb")) {
      n.color_cases++;
      const std::vector<std::vector<double>> expected = c.at("rgb").get<std::vector<std::vector<double>>>();
      EXPECT_EQ(xs.size(), expected.size()) << name;
      for (size_t i = 0; i < std::min(xs.size(), expected.size()); i++) {
        const glm::dvec3 got = color_at(tf, xs[i]);
        for (int k = 0; k < 3; k++) {
          n.worst = std::max(n.worst, std::abs(got[k] - expected[i][k]));
          EXPECT_NEAR(got[k], expected[i][k], 1e-6) << name << " channel " << k << " at x = " << xs[i];
          n.values++;
        }
      }
    }
    if (c.contains("nan_rgb")) {
      const std::vector<double> expected = c.at("nan_rgb").get<std::vector<double>>();
      const glm::dvec3 got = color_at(tf, std::nan(""));
      for (int k = 0; k < 3; k++) EXPECT_EQ(got[k], expected[k]) << name << " NaN colour";
      n.values += 3;
    }
  }
  return n;
}

TEST(TransferFunction, ReproducesVtkVectors) {
  const std::string path = test::data_file("tf_vectors.json");
  const VectorCounts n = check_vectors(path);
  // The file holds opacity cases and colour cases in all four spaces.
  EXPECT_GE(n.opacity_cases, 4);
  EXPECT_GE(n.color_cases, 5);
  std::cout << "tf_vectors.json: " << n.values << " values, max abs error " << n.worst << "\n";
}

TEST(TransferFunction, ReproducesParaViewsVtkForStepCielabAndUnwrappedHsv) {
  // Written by tests/data/make_tf_vectors.py with ParaView 5.11's VTK.
  const VectorCounts n = check_vectors(test::source_dir() + "/tests/data/tf_vectors_paraview.json");
  EXPECT_EQ(n.color_cases, 8);
  std::cout << "tf_vectors_paraview.json: " << n.values << " values, max abs error " << n.worst << "\n";
}

TEST(TransferFunction, LinearSegmentAndClamping) {
  const TransferFunction tf = one_segment(0.5, 0.0);
  EXPECT_DOUBLE_EQ(opacity_at(tf, -5), 0.0);   // before the first point: its value
  EXPECT_DOUBLE_EQ(opacity_at(tf, 0), 0.0);
  EXPECT_DOUBLE_EQ(opacity_at(tf, 25), 0.25);
  EXPECT_DOUBLE_EQ(opacity_at(tf, 100), 1.0);
  EXPECT_DOUBLE_EQ(opacity_at(tf, 1e9), 1.0);  // after the last point: its value
}

TEST(TransferFunction, MidpointMovesTheHalfwayValue) {
  // midpoint 0.2, sharpness 0: s = 0.5 s0 / 0.2 below s0 = 0.2,
  // s = 0.5 + 0.5 (s0 - 0.2) / 0.8 above.
  const TransferFunction tf = one_segment(0.2, 0.0);
  EXPECT_NEAR(opacity_at(tf, 10), 0.25, 1e-15);   // s0 0.1 -> 0.25
  EXPECT_NEAR(opacity_at(tf, 20), 0.5, 1e-15);    // the midpoint reaches the halfway value
  EXPECT_NEAR(opacity_at(tf, 60), 0.75, 1e-15);   // s0 0.6 -> 0.5 + 0.5 * 0.4 / 0.8
  EXPECT_NEAR(opacity_at(tf, 90), 0.9375, 1e-15); // s0 0.9 -> 0.5 + 0.5 * 0.7 / 0.8
}

TEST(TransferFunction, SharpnessHermiteByHand) {
  // midpoint 0.5, sharpness 0.5 at x = 25: s0 = 0.25; power 1 + 10 * 0.5 = 6,
  // s = 0.5 * 0.5^6 = 1/128; slope t = (1 - 0.5) * 1 = 0.5;
  // y = h2 + (h3 + h4) t with h2 = -2 s^3 + 3 s^2, h3 + h4 = 2 s^3 - 3 s^2 + s.
  const double s = 1.0 / 128.0;
  const double expected = (-2 * s * s * s + 3 * s * s) + 0.5 * (2 * s * s * s - 3 * s * s + s);
  const TransferFunction tf = one_segment(0.5, 0.5);
  EXPECT_NEAR(opacity_at(tf, 25), expected, 1e-15);
  EXPECT_NEAR(expected, 0.0039973259, 1e-10);
  // Symmetric about the midpoint: y(75) = 1 - y(25).
  EXPECT_NEAR(opacity_at(tf, 75), 1.0 - expected, 1e-15);
  EXPECT_NEAR(opacity_at(tf, 50), 0.5, 1e-15);
}

TEST(TransferFunction, SharpnessExtremes) {
  // Above 0.99: a step at the midpoint, the first value strictly before it.
  const TransferFunction step = one_segment(0.3, 1.0);
  EXPECT_DOUBLE_EQ(opacity_at(step, 29.999), 0.0);
  EXPECT_DOUBLE_EQ(opacity_at(step, 30), 1.0);
  const TransferFunction almost_step = one_segment(0.3, 0.995);
  EXPECT_DOUBLE_EQ(opacity_at(almost_step, 29.9), 0.0);
  // Below 0.01: linear, although the sharpness is not zero.
  const TransferFunction almost_linear = one_segment(0.5, 0.009);
  EXPECT_DOUBLE_EQ(opacity_at(almost_linear, 30), 0.3);
  // Just above 0.01: the Hermite form, visibly not linear at s0 = 0.3.
  const TransferFunction shaped = one_segment(0.5, 0.2);
  EXPECT_GT(std::abs(opacity_at(shaped, 30) - 0.3), 0.01);
}

TEST(TransferFunction, DuplicateXIsADiscontinuity) {
  TransferFunction tf;
  tf.opacities = {{0, 0.0}, {50, 0.2}, {50, 0.8}, {100, 1.0}};
  EXPECT_DOUBLE_EQ(opacity_at(tf, 50), 0.2);          // on the point: the first of the pair
  EXPECT_NEAR(opacity_at(tf, 50.0001), 0.8, 1e-5);    // after it: from the second
  EXPECT_DOUBLE_EQ(opacity_at(tf, 25), 0.1);
}

TEST(TransferFunction, RgbHalfway) {
  TransferFunction tf;
  tf.colors = {{0, {1, 0, 0}}, {10, {0, 0, 1}}};
  const glm::dvec3 c = color_at(tf, 5);
  EXPECT_DOUBLE_EQ(c.x, 0.5);
  EXPECT_DOUBLE_EQ(c.y, 0.0);
  EXPECT_DOUBLE_EQ(c.z, 0.5);
}

TEST(TransferFunction, HsvWrapTakesTheShortWayRound) {
  // Red (hue 0) to blue (hue 2/3): the short way passes magenta (hue 5/6), not green.
  TransferFunction tf;
  tf.color_space = ColorSpace::hsv;
  tf.hsv_wrap = true;
  tf.colors = {{0, {1, 0, 0}}, {10, {0, 0, 1}}};
  const glm::dvec3 c = color_at(tf, 5);
  EXPECT_NEAR(c.x, 1.0, 1e-12);
  EXPECT_NEAR(c.y, 0.0, 1e-12);
  EXPECT_NEAR(c.z, 1.0, 1e-12);
  // Unwrapped (ParaView's presets), the long way: halfway is green (hue 1/3).
  tf.hsv_wrap = false;
  const glm::dvec3 g = color_at(tf, 5);
  EXPECT_NEAR(g.x, 0.0, 1e-12);
  EXPECT_NEAR(g.y, 1.0, 1e-12);
  EXPECT_NEAR(g.z, 0.0, 1e-12);
  tf.hsv_wrap = true;
  // Red to green (hue 1/3): no wrap, halfway is yellow (hue 1/6).
  tf.colors = {{0, {1, 0, 0}}, {10, {0, 1, 0}}};
  const glm::dvec3 y = color_at(tf, 5);
  EXPECT_NEAR(y.x, 1.0, 1e-12);
  EXPECT_NEAR(y.y, 1.0, 1e-12);
  EXPECT_NEAR(y.z, 0.0, 1e-12);
}

TEST(TransferFunction, LabGreyRampIsPerceptual) {
  // Black to white in Lab: halfway is L* = 50, i.e. Y = ((50 + 16) / 116)^3,
  // which the sRGB curve turns into 1.055 Y^(1/2.4) - 0.055 on every channel.
  TransferFunction tf;
  tf.color_space = ColorSpace::lab;
  tf.colors = {{0, glm::dvec3(0.0)}, {10, glm::dvec3(1.0)}};
  const double y = std::pow(66.0 / 116.0, 3.0);
  // VTK's white (0.9505, 1, 1.089) and 4-digit matrices leave a grey a few
  // 1e-4 off neutral; the luminance channel is exact.
  const double grey = 1.055 * std::pow(y, 1.0 / 2.4) - 0.055;
  const glm::dvec3 c = color_at(tf, 5);
  EXPECT_NEAR(c.y, grey, 2e-3);
  EXPECT_NEAR(c.x, grey, 2e-3);
  EXPECT_NEAR(c.z, grey, 2e-3);
  EXPECT_NEAR(grey, 0.4663, 1e-4);
  // Not the RGB midpoint.
  EXPECT_GT(std::abs(c.y - 0.5), 0.02);
}

TEST(TransferFunction, DivergingPassesThroughWhite) {
  // Moreland's cool to warm: distinct saturated ends get a neutral midpoint
  // of M = max(M1, M2, 88), so the centre is a light grey, r = g = b.
  TransferFunction tf;
  tf.color_space = ColorSpace::diverging;
  tf.colors = {{0, {0.230, 0.299, 0.754}}, {1, {0.706, 0.016, 0.150}}};
  const glm::dvec3 c = color_at(tf, 0.5);
  EXPECT_NEAR(c.x, c.y, 2e-3);
  EXPECT_NEAR(c.y, c.z, 2e-3);
  EXPECT_GT(c.y, 0.8);
  // Both halves stay saturated on their own side.
  EXPECT_GT(color_at(tf, 0.25).z, color_at(tf, 0.25).x);
  EXPECT_GT(color_at(tf, 0.75).x, color_at(tf, 0.75).z);
}

TEST(TransferFunction, ExtinctionAndUnitDistance) {
  EXPECT_DOUBLE_EQ(extinction(0.0, 1.0), 0.0);
  EXPECT_NEAR(extinction(0.5, 2.0), std::log(2.0) / 2.0, 1e-15);
  // Opacity 1 is clamped to 1 - 1e-6 before the log.
  EXPECT_NEAR(extinction(1.0, 1.0), -std::log(1e-6), 1e-6);
  Volume volume;
  volume.spacing = {3.2, 3.2, 1.5};
  TransferFunction tf;
  EXPECT_DOUBLE_EQ(opacity_unit_distance(tf, volume), 1.5);
  tf.opacity_unit_distance = 4.0;
  EXPECT_DOUBLE_EQ(opacity_unit_distance(tf, volume), 4.0);
}

TEST(TransferFunction, DefinedRangeSpansBothLists) {
  TransferFunction tf;
  tf.colors = {{-10, glm::dvec3(0.0)}, {50, glm::dvec3(1.0)}};
  tf.opacities = {{0, 0.0}, {80, 1.0}};
  const ValueRange r = defined_range(tf);
  EXPECT_DOUBLE_EQ(r.min, -10);
  EXPECT_DOUBLE_EQ(r.max, 80);
}

TEST(TransferFunction, ParsesParaViewPresets) {
  const std::string json = R"([{
    "Name": "test", "ColorSpace": "Diverging", "Creator": "ParaView",
    "NanColor": [1, 1, 0], "OpacityUnitDistance": 2.5,
    "RGBPoints": [0, 0, 0, 1, 100, 1, 0, 0],
    "Points": [0, 0, 0.5, 0, 50, 0.5, 0.3, 0.2, 100, 1, 0.5, 0]
  }])";
  const TransferFunction tf = parse_transfer_function(json, "test.json");
  EXPECT_EQ(tf.name, "test");
  EXPECT_EQ(tf.color_space, ColorSpace::diverging);
  ASSERT_TRUE(tf.opacity_unit_distance.has_value());
  EXPECT_DOUBLE_EQ(*tf.opacity_unit_distance, 2.5);
  ASSERT_EQ(tf.colors.size(), 2u);
  ASSERT_EQ(tf.opacities.size(), 3u);
  EXPECT_DOUBLE_EQ(tf.opacities[1].midpoint, 0.3);
  EXPECT_DOUBLE_EQ(tf.opacities[1].sharpness, 0.2);
  // A bare object is accepted too, and ColorSpace defaults to RGB.
  const TransferFunction bare = parse_transfer_function(
      R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [0, 0, 0.5, 0, 1, 1, 0.5, 0]})", "bare.json");
  EXPECT_EQ(bare.color_space, ColorSpace::rgb);
  EXPECT_FALSE(bare.opacity_unit_distance.has_value());
}

TEST(TransferFunction, SaveLoadRoundTripIsExact) {
  TransferFunction tf;
  tf.name = "round trip";
  tf.color_space = ColorSpace::lab;
  tf.opacity_unit_distance = 0.1 + 0.2;  // not representable in short decimal
  tf.colors = {{-3.7, {0.1, 0.2, 1.0 / 3.0}}, {1234.5678, {1, 0.5, 0}}};
  tf.opacities = {{-3.7, 0.0, 0.5, 0.0}, {100.0 / 7.0, 0.123456789, 0.25, 0.75}, {1234.5678, 1.0, 0.5, 0.0}};
  const std::string dir = test::scratch_dir("transfer-roundtrip");
  const std::string path = dir + "/tf.json";
  save_transfer_function(path, tf);
  const TransferFunction back = load_transfer_function(path);
  EXPECT_EQ(back.name, tf.name);
  EXPECT_EQ(back.color_space, tf.color_space);
  EXPECT_EQ(*back.opacity_unit_distance, *tf.opacity_unit_distance);
  ASSERT_EQ(back.colors.size(), tf.colors.size());
  ASSERT_EQ(back.opacities.size(), tf.opacities.size());
  for (size_t i = 0; i < tf.colors.size(); i++) {
    EXPECT_EQ(back.colors[i].x, tf.colors[i].x);
    EXPECT_EQ(back.colors[i].rgb, tf.colors[i].rgb);
  }
  for (size_t i = 0; i < tf.opacities.size(); i++) {
    EXPECT_EQ(back.opacities[i].x, tf.opacities[i].x);
    EXPECT_EQ(back.opacities[i].alpha, tf.opacities[i].alpha);
    EXPECT_EQ(back.opacities[i].midpoint, tf.opacities[i].midpoint);
    EXPECT_EQ(back.opacities[i].sharpness, tf.opacities[i].sharpness);
  }
}

TEST(TransferFunction, MissingFileIsBadInput) {
  try {
    load_transfer_function("/nonexistent/tf.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::bad_input);
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/tf.json: ", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace lamina
