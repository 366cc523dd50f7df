#include "lamina/image/image.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "lamina/common/error.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb_image.h>

namespace lamina {

Image with_background(const Image& image, const glm::vec3& background) {
  Image out = image;
  for (auto& p : out.pixels) p = glm::vec4(over_background(p, background), 1.0f);
  return out;
}

namespace {

// The displayed 8-bit RGB of `image` over `background` (SPEC 5).
std::vector<uint8_t> png_bytes(const Image& image, const glm::vec3& background) {
  std::vector<uint8_t> bytes(size_t(image.width) * size_t(image.height) * 3);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const glm::vec3 c = over_background(image.pixels[i], background);
    for (int k = 0; k < 3; ++k) {
      const float v = std::isfinite(c[k]) ? std::clamp(c[k], 0.0f, 1.0f) : 0.0f;
      bytes[3 * i + size_t(k)] = uint8_t(std::lround(v * 255.0f));
    }
  }
  return bytes;
}

}  // namespace

void write_png(const std::string& path, const Image& image, const glm::vec3& background) {
  const std::vector<uint8_t> bytes = png_bytes(image, background);
  if (!stbi_write_png(path.c_str(), image.width, image.height, 3, bytes.data(), image.width * 3))
    throw_bad_input(path, "cannot write PNG");
}

std::string encode_png(const Image& image, const glm::vec3& background) {
  const std::vector<uint8_t> bytes = png_bytes(image, background);
  std::string file;
  const auto append = [](void* out, void* data, int size) { static_cast<std::string*>(out)->append(static_cast<const char*>(data), size_t(size)); };
  if (!stbi_write_png_to_func(append, &file, image.width, image.height, 3, bytes.data(), image.width * 3))
    throw_bad_input("image", "cannot encode PNG");
  return file;
}

Image read_png(const std::string& path) {
  int w = 0, h = 0, n = 0;
  uint8_t* data = stbi_load(path.c_str(), &w, &h, &n, 4);
  if (!data) throw_bad_input(path, std::string("cannot read PNG: ") + stbi_failure_reason());
  Image image(w, h);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = glm::vec4(data[4 * i], data[4 * i + 1], data[4 * i + 2], data[4 * i + 3]) / 255.0f;
  stbi_image_free(data);
  return image;
}

void write_pfm(const std::string& path, const Image& image, const glm::vec3& background) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw_bad_input(path, "cannot open for writing");
  out << "PF\n" << image.width << " " << image.height << "\n-1.0\n";
  std::vector<float> row(size_t(image.width) * 3);
  for (int y = image.height - 1; y >= 0; --y) {
    for (int x = 0; x < image.width; ++x) {
      const glm::vec3 c = over_background(image.at(x, y), background);
      for (int k = 0; k < 3; ++k) row[3 * size_t(x) + size_t(k)] = c[k];
    }
    out.write(reinterpret_cast<const char*>(row.data()), std::streamsize(row.size() * sizeof(float)));
  }
  if (!out) throw_bad_input(path, "write failed");
}

Image read_pfm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_bad_input(path, "cannot open");
  std::string magic;
  int64_t w = 0, h = 0;
  double scale = 0;
  in >> magic >> w >> h >> scale;
  if (!in || (magic != "PF" && magic != "Pf")) throw_bad_input(path, "not a PFM file (expected PF or Pf header)");
  if (w <= 0 || h <= 0 || w > 65536 || h > 65536) throw_bad_input(path, "PFM size out of range");
  if (scale == 0 || !std::isfinite(scale)) throw_bad_input(path, "PFM scale must be non-zero");
  in.get();  // the single whitespace byte after the header
  const int channels = magic == "PF" ? 3 : 1;
  const bool little = scale < 0;
  std::vector<float> row(size_t(w) * size_t(channels));
  Image image(int(w), int(h), glm::vec4(0, 0, 0, 1));
  for (int64_t y = h - 1; y >= 0; --y) {
    in.read(reinterpret_cast<char*>(row.data()), std::streamsize(row.size() * sizeof(float)));
    if (!in) throw_bad_input(path, "PFM data is truncated");
    for (int64_t x = 0; x < w; ++x) {
      for (int k = 0; k < 3; ++k) {
        float v = row[size_t(x) * size_t(channels) + size_t(channels == 3 ? k : 0)];
        if (!little) {
          uint32_t bits;
          std::memcpy(&bits, &v, 4);
          bits = __builtin_bswap32(bits);
          std::memcpy(&v, &bits, 4);
        }
        image.at(int(x), int(y))[k] = v;
      }
    }
  }
  return image;
}

Image read_image(const std::string& path) {
  auto ends_with = [&](const char* ext) {
    const size_t n = std::strlen(ext);
    return path.size() >= n && std::equal(path.end() - std::ptrdiff_t(n), path.end(), ext,
                                          [](char a, char b) { return std::tolower(a) == b; });
  };
  if (ends_with(".pfm")) return read_pfm(path);
  if (ends_with(".png")) return read_png(path);
  throw_bad_input(path, "unknown image type (expected .pfm or .png)");
}

ErrorMetrics compare_images(const Image& test, const Image& reference, const CompareParams& params) {
  if (test.width != reference.width || test.height != reference.height)
    throw Error(ErrorKind::bad_input, "images differ in size: " + std::to_string(test.width) + "x" +
                                          std::to_string(test.height) + " vs " + std::to_string(reference.width) +
                                          "x" + std::to_string(reference.height));
  const int channels = params.include_alpha ? 4 : 3;
  std::vector<float> errors;
  errors.reserve(test.pixels.size() * size_t(channels));
  double sum_sq = 0;
  ErrorMetrics m;
  for (size_t i = 0; i < test.pixels.size(); ++i) {
    for (int k = 0; k < channels; ++k) {
      const double e = std::abs(double(test.pixels[i][k]) - double(reference.pixels[i][k]));
      // NaN counts as the largest possible error rather than vanishing from max().
      const double err = std::isfinite(e) ? e : std::numeric_limits<double>::infinity();
      errors.push_back(float(err));
      sum_sq += err * err;
      m.max_abs = std::max(m.max_abs, err);
    }
  }
  if (errors.empty()) return m;
  m.rmse = std::sqrt(sum_sq / double(errors.size()));
  const size_t rank = std::min(errors.size() - 1, size_t(std::ceil(0.99 * double(errors.size()))) - 1);
  std::nth_element(errors.begin(), errors.begin() + std::ptrdiff_t(rank), errors.end());
  m.p99 = errors[rank];
  m.psnr = m.rmse > 0 ? 20.0 * std::log10(1.0 / m.rmse) : std::numeric_limits<double>::infinity();
  return m;
}

bool has_non_finite(const Image& image) {
  for (const auto& p : image.pixels)
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(p[k])) return true;
  return false;
}

double covered_fraction(const Image& image, float threshold) {
  if (image.pixels.empty()) return 0;
  size_t covered = 0;
  for (const auto& p : image.pixels) covered += p.w > threshold;
  return double(covered) / double(image.pixels.size());
}

}  // namespace lamina
