// Image files (PNG, PFM) and the error metrics of docs/spec.md section 5.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <vector>

#include <glm/common.hpp>

#include "lamina/common/error.h"
#include "lamina/image/image.h"
#include "support/test_support.h"

namespace lamina {
namespace {

// A 5x3 image whose every pixel differs, with partial alpha.
Image make_gradient_image() {
  Image image(5, 3);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      image.at(x, y) = glm::vec4(0.1f * float(x), 0.3f * float(y), 0.05f * float(x + y), 0.2f + 0.1f * float(x));
  return image;
}

std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(ImageTest, BackgroundIsAddedUnderPremultipliedColour) {
  const glm::vec3 c = over_background(glm::vec4(0.2f, 0.1f, 0.0f, 0.25f), glm::vec3(1.0f, 0.5f, 0.0f));
  EXPECT_FLOAT_EQ(c.x, 0.2f + 0.75f * 1.0f);
  EXPECT_FLOAT_EQ(c.y, 0.1f + 0.75f * 0.5f);
  EXPECT_FLOAT_EQ(c.z, 0.0f);
  const Image out = with_background(make_gradient_image(), glm::vec3(0.5f));
  for (const auto& p : out.pixels) EXPECT_EQ(p.w, 1.0f);
}

TEST(ImageTest, PfmRoundTripIsExact) {
  const std::string dir = test::scratch_dir("image-pfm");
  const Image image = make_gradient_image();
  const glm::vec3 background(0.25f, 0.5f, 0.75f);
  write_pfm(dir + "/a.pfm", image, background);
  const Image back = read_image(dir + "/a.pfm");
  ASSERT_EQ(back.width, image.width);
  ASSERT_EQ(back.height, image.height);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const glm::vec3 expected = over_background(image.at(x, y), background);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(back.at(x, y)[k], expected[k]) << x << "," << y;
      EXPECT_EQ(back.at(x, y).w, 1.0f);
    }
}

TEST(ImageTest, PfmLayoutIsLittleEndianBottomRowFirst) {
  const std::string dir = test::scratch_dir("image-pfm-layout");
  Image image(2, 2);
  image.at(0, 0) = glm::vec4(1, 0, 0, 1);  // top left: red
  image.at(1, 1) = glm::vec4(0, 0, 1, 1);  // bottom right: blue
  write_pfm(dir + "/b.pfm", image, glm::vec3(0.0f));
  const std::vector<char> bytes = read_bytes(dir + "/b.pfm");
  const std::string header = "PF\n2 2\n-1.0\n";
  ASSERT_EQ(bytes.size(), header.size() + 2 * 2 * 3 * sizeof(float));
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + std::ptrdiff_t(header.size())), header);
  std::vector<float> values(12);
  for (size_t i = 0; i < values.size(); ++i) {
    // Assemble each float from little-endian bytes, whatever this machine's order.
    uint32_t bits = 0;
    for (int b = 0; b < 4; ++b) bits |= uint32_t(uint8_t(bytes[header.size() + 4 * i + size_t(b)])) << (8 * b);
    std::memcpy(&values[i], &bits, 4);
  }
  // First stored row is the bottom one: (0,1) black, then (1,1) blue.
  EXPECT_EQ(values[0], 0.0f);
  EXPECT_EQ(values[5], 1.0f);
  // Second stored row is the top one: (0,0) red.
  EXPECT_EQ(values[6], 1.0f);
  EXPECT_EQ(values[7], 0.0f);
}

TEST(ImageTest, PfmBigEndianAndGreyAreRead) {
  const std::string dir = test::scratch_dir("image-pfm-be");
  {
    std::ofstream out(dir + "/be.pfm", std::ios::binary);
    out << "Pf\n2 1\n1.0\n";
    for (float v : {0.5f, 2.0f}) {
      uint32_t bits;
      std::memcpy(&bits, &v, 4);
      const char be[4] = {char(bits >> 24), char(bits >> 16), char(bits >> 8), char(bits)};
      out.write(be, 4);
    }
  }
  const Image image = read_pfm(dir + "/be.pfm");
  ASSERT_EQ(image.width, 2);
  ASSERT_EQ(image.height, 1);
  EXPECT_EQ(image.at(0, 0), glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
  EXPECT_EQ(image.at(1, 0), glm::vec4(2.0f, 2.0f, 2.0f, 1.0f));
}

TEST(ImageTest, PngRoundTripQuantisesTo8BitsAndClamps) {
  const std::string dir = test::scratch_dir("image-png");
  Image image = make_gradient_image();
  image.at(0, 0) = glm::vec4(2.0f, -1.0f, 0.5f, 1.0f);  // out of range: clamped
  const glm::vec3 background(0.1f, 0.2f, 0.3f);
  write_png(dir + "/a.png", image, background);
  const Image back = read_image(dir + "/a.png");
  ASSERT_EQ(back.width, image.width);
  ASSERT_EQ(back.height, image.height);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const glm::vec3 expected = glm::clamp(over_background(image.at(x, y), background), 0.0f, 1.0f);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(back.at(x, y)[k], expected[k], 0.5 / 255 + 1e-6) << x << "," << y;
      EXPECT_EQ(back.at(x, y).w, 1.0f);
    }
  EXPECT_EQ(back.at(0, 0).x, 1.0f);
  EXPECT_EQ(back.at(0, 0).y, 0.0f);
}

TEST(ImageTest, BadFilesThrowOneLineErrors) {
  const std::string dir = test::scratch_dir("image-bad");
  {
    std::ofstream(dir + "/short.pfm", std::ios::binary) << "PF\n4 4\n-1.0\n" << "abcd";
    std::ofstream(dir + "/magic.pfm", std::ios::binary) << "P6\n4 4\n255\n";
    std::ofstream(dir + "/huge.pfm", std::ios::binary) << "PF\n100000000 100000000\n-1.0\n";
    std::ofstream(dir + "/zero.pfm", std::ios::binary) << "PF\n1 1\n0\n";
    std::ofstream(dir + "/bad.png", std::ios::binary) << "not a png";
  }
  for (const char* name : {"short.pfm", "magic.pfm", "huge.pfm", "zero.pfm", "bad.png", "missing.pfm", "x.tiff"}) {
    const std::string path = dir + "/" + name;
    try {
      read_image(path);
      ADD_FAILURE() << name << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind, ErrorKind::bad_input) << name;
      const std::string message = e.what();
      EXPECT_NE(message.find(path), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
}

TEST(ImageTest, MetricsOnHandMadeImages) {
  // 10 pixels x 4 channels = 40 values; one channel of one pixel off by 0.5,
  // one by 0.1: RMSE = sqrt((0.25 + 0.01) / 40), max 0.5.
  Image reference(10, 1, glm::vec4(0.5f));
  Image test = reference;
  test.at(3, 0).y += 0.5f;
  test.at(7, 0).w -= 0.1f;
  const ErrorMetrics m = compare_images(test, reference);
  EXPECT_NEAR(m.rmse, std::sqrt(0.26 / 40), 1e-7);
  EXPECT_NEAR(m.max_abs, 0.5, 1e-7);
  EXPECT_NEAR(m.psnr, 20 * std::log10(1 / std::sqrt(0.26 / 40)), 1e-5);
  // 99th percentile of 40 values: the 40th smallest (ceil(0.99 * 40) = 40).
  EXPECT_NEAR(m.p99, 0.5, 1e-7);

  // Without alpha only 30 values, and the alpha error is ignored.
  const ErrorMetrics rgb = compare_images(test, reference, {.include_alpha = false});
  EXPECT_NEAR(rgb.rmse, std::sqrt(0.25 / 30), 1e-7);

  const ErrorMetrics same = compare_images(reference, reference);
  EXPECT_EQ(same.rmse, 0);
  EXPECT_EQ(same.max_abs, 0);
  EXPECT_TRUE(std::isinf(same.psnr));
}

TEST(ImageTest, P99IgnoresTheWorstPercent) {
  // 100 pixels x 3 channels: 2 values off by 1 (< 1% of 300), 298 off by 0.01.
  Image reference(100, 1, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
  Image test = reference;
  for (auto& p : test.pixels) p += glm::vec4(0.01f, 0.01f, 0.01f, 0.0f);
  test.at(0, 0).x = 1.0f;
  test.at(1, 0).z = 1.0f;
  const ErrorMetrics m = compare_images(test, reference, {.include_alpha = false});
  EXPECT_NEAR(m.p99, 0.01, 1e-6);
  EXPECT_NEAR(m.max_abs, 1.0, 1e-6);
}

TEST(ImageTest, NanCountsAsAnError) {
  Image reference(4, 4, glm::vec4(0.5f));
  Image test = reference;
  test.at(2, 1).z = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(has_non_finite(test));
  EXPECT_FALSE(has_non_finite(reference));
  const ErrorMetrics m = compare_images(test, reference);
  EXPECT_FALSE(m.rmse < 1e-3) << "a NaN pixel must not look like a match";
  EXPECT_FALSE(m.max_abs < 1e-3);
  EXPECT_FALSE(m.psnr > 10);
  test.at(2, 1).z = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(has_non_finite(test));
}

TEST(ImageTest, SizeMismatchThrows) {
  EXPECT_THROW(compare_images(Image(4, 4), Image(4, 5)), Error);
}

TEST(ImageTest, CoveredFraction) {
  Image image(4, 1);
  image.at(1, 0).w = 0.5f;
  image.at(2, 0).w = 1e-4f;  // below the default threshold
  EXPECT_DOUBLE_EQ(covered_fraction(image), 0.25);
  EXPECT_DOUBLE_EQ(covered_fraction(image, 1e-5f), 0.5);
  EXPECT_DOUBLE_EQ(covered_fraction(Image()), 0.0);
}

}  // namespace
}  // namespace lamina
