// viewer_check SCREENSHOT REFERENCE X Y MAX_RMSE MIN_COVERED
//
// Crops the reference's size at (X, Y) (pixels from the top-left corner) out
// of a lamina-viewer screenshot and checks that the crop is a picture (at
// least MIN_COVERED of its pixels differ from its top-left pixel, the
// background, by more than 8/255 in some channel) and
// matches REFERENCE (`lamina render` of the same view) with an RGB RMSE of at
// most MAX_RMSE. Prints the figures; exit code 0 when both hold, 1 otherwise.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>

#include <glm/common.hpp>

#include "lamina/image/image.h"

namespace {

double lit_fraction(const lamina::Image& image) {
  const glm::vec4 background = image.at(0, 0);
  size_t lit = 0;
  for (const glm::vec4& p : image.pixels) {
    const glm::vec4 d = glm::abs(p - background);
    if (std::max({d.x, d.y, d.z}) > 8.0f / 255) ++lit;
  }
  return double(lit) / double(image.pixels.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: viewer_check SCREENSHOT REFERENCE X Y MAX_RMSE MIN_COVERED\n");
    return 2;
  }
  try {
    const lamina::Image screenshot = lamina::read_png(argv[1]);
    const lamina::Image reference = lamina::read_png(argv[2]);
    const int x0 = std::stoi(argv[3]), y0 = std::stoi(argv[4]);
    const double max_rmse = std::stod(argv[5]), min_covered = std::stod(argv[6]);
    if (x0 < 0 || y0 < 0 || x0 + reference.width > screenshot.width || y0 + reference.height > screenshot.height) {
      std::fprintf(stderr, "viewer_check: %s: %dx%d screenshot cannot hold a %dx%d panel at %d,%d\n", argv[1],
                   screenshot.width, screenshot.height, reference.width, reference.height, x0, y0);
      return 1;
    }
    lamina::Image panel(reference.width, reference.height);
    for (int y = 0; y < panel.height; ++y)
      for (int x = 0; x < panel.width; ++x) panel.at(x, y) = screenshot.at(x0 + x, y0 + y);
    const lamina::ErrorMetrics m = lamina::compare_images(panel, reference, {.include_alpha = false});
    const double covered = lit_fraction(panel), reference_covered = lit_fraction(reference);
    std::printf("viewer_check: panel %dx%d at %d,%d: lit %.4f (reference %.4f), rmse %.5f, max_abs %.4f, p99 %.4f\n",
                panel.width, panel.height, x0, y0, covered, reference_covered, m.rmse, m.max_abs, m.p99);
    bool ok = true;
    if (covered < min_covered) {
      std::fprintf(stderr, "viewer_check: the 3D panel is blank (lit %.4f < %.4f)\n", covered, min_covered);
      ok = false;
    }
    if (m.rmse > max_rmse) {
      std::fprintf(stderr, "viewer_check: the 3D panel differs from lamina render (rmse %.5f > %.5f)\n", m.rmse,
                   max_rmse);
      ok = false;
    }
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "viewer_check: %s\n", e.what());
    return 1;
  }
}
