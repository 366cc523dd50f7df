#include "lamina/serve/slices.h"

#include <algorithm>
#include <cmath>

namespace lamina {

SliceImage extract_slice(const Volume& volume, int axis, const glm::dvec3& point, ValueRange window) {
  // The image's horizontal and vertical voxel axes, and whether rows run up the axis.
  static constexpr int kAcross[3] = {1, 0, 0};
  static constexpr int kDown[3] = {2, 2, 1};
  static constexpr bool kUp[3] = {true, true, false};
  const int u = kAcross[axis], v = kDown[axis];
  const glm::ivec3 dims = volume.dims;
  SliceImage s;
  s.axis = axis;
  s.index = std::clamp(int(std::floor(point[axis] * dims[axis])), 0, dims[axis] - 1);
  s.width = dims[u];
  s.height = dims[v];
  s.extent_x = dims[u] * volume.spacing[u];
  s.extent_y = dims[v] * volume.spacing[v];
  s.pixels.resize(size_t(s.width) * size_t(s.height));
  const double scale = window.width() > 0 ? 255.0 / window.width() : 0.0;
  glm::i64vec3 ijk(0);
  ijk[axis] = s.index;
  for (int row = 0; row < s.height; ++row) {
    ijk[v] = kUp[axis] ? s.height - 1 - row : row;
    for (int col = 0; col < s.width; ++col) {
      ijk[u] = col;
      const double x = data_value(volume, ijk.x, ijk.y, ijk.z);
      const double g = std::isfinite(x) ? std::clamp((x - window.min) * scale, 0.0, 255.0) : 0.0;
      s.pixels[size_t(row) * size_t(s.width) + size_t(col)] = uint8_t(std::lround(g));
    }
  }
  return s;
}

}  // namespace lamina
