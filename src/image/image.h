// Float RGBA images, their files (PNG, PFM) and the error metrics of docs/spec.md section 5.
//
// An Image holds what a renderer composited: linear, premultiplied RGBA
// *before* the background is added. Row 0 is the top of the picture.
// The background is applied only when an image is written or shown:
//   pixel = rgb + (1 - a) * background.
#pragma once

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <string>
#include <vector>

namespace lamina {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<glm::vec4> pixels;  // width * height, row-major from the top row

  Image() = default;
  Image(int width, int height, glm::vec4 fill = glm::vec4(0.0f))
      : width(width), height(height), pixels(size_t(width) * size_t(height), fill) {}
  glm::vec4& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
  const glm::vec4& at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

// The displayed colour of a premultiplied sample over `background` (SPEC 3).
inline glm::vec3 over_background(const glm::vec4& premultiplied, const glm::vec3& background) {
  return glm::vec3(premultiplied) + (1.0f - premultiplied.w) * background;
}

// The image with the background composited in; alpha becomes 1.
Image with_background(const Image& image, const glm::vec3& background);

// PNG: `pixel` clamped to [0, 1], 8 bits per channel, no gamma (SPEC 5).
void write_png(const std::string& path, const Image& image, const glm::vec3& background);
// The same PNG file's bytes, in memory (for a notebook to display).
std::string encode_png(const Image& image, const glm::vec3& background);
// Reads a PNG as straight 8-bit RGBA scaled to [0, 1] (alpha 1 where absent).
Image read_png(const std::string& path);

// PFM: RGB of `pixel`, little-endian, scale -1, rows bottom to top (SPEC 5).
void write_pfm(const std::string& path, const Image& image, const glm::vec3& background);
// Reads a colour ("PF") or grey ("Pf") PFM of either endianness; alpha is 1.
Image read_pfm(const std::string& path);

// Reads .pfm or .png by extension.
Image read_image(const std::string& path);

// Error of `test` against `reference` over all pixels and the chosen channels,
// in [0, 1] units (SPEC 5). Images must have the same size.
struct ErrorMetrics {
  double rmse = 0;
  double max_abs = 0;
  double p99 = 0;    // 99th percentile of the absolute error
  double psnr = 0;   // 20 log10(1 / rmse); infinity when rmse == 0
};
struct CompareParams {
  bool include_alpha = true;  // false: RGB only (images read from PFM/PNG carry no alpha)
};
ErrorMetrics compare_images(const Image& test, const Image& reference, const CompareParams& params = {});

// True when some channel of some pixel is NaN or infinite.
bool has_non_finite(const Image& image);

// Fraction of pixels whose alpha exceeds `threshold` (0 means a blank picture).
double covered_fraction(const Image& image, float threshold = 1e-3f);

}  // namespace lamina
