#include "lamina/volume/gradient.h"

#include <algorithm>
#include <limits>

#include "lamina/common/parallel.h"

namespace lamina {

std::vector<glm::vec3> central_difference_gradients(const Volume& volume) {
  const std::vector<float> s = data_values(volume);
  const glm::ivec3 n = volume.dims;
  std::vector<glm::vec3> g(s.size());
  if (s.empty()) return g;
  // Neighbour indices clamp at the edges (SPEC 3), yet the divisor stays 2 h.
  const glm::dvec3 inv_2h = 0.5 / volume.spacing;
  parallel_for(0, n.z, [&](int64_t k) {
    const int64_t k0 = std::max<int64_t>(k - 1, 0), k1 = std::min<int64_t>(k + 1, n.z - 1);
    for (int64_t j = 0; j < n.y; ++j) {
      const int64_t j0 = std::max<int64_t>(j - 1, 0), j1 = std::min<int64_t>(j + 1, n.y - 1);
      for (int64_t i = 0; i < n.x; ++i) {
        const int64_t i0 = std::max<int64_t>(i - 1, 0), i1 = std::min<int64_t>(i + 1, n.x - 1);
        g[volume.index(i, j, k)] = glm::vec3(
            float((double(s[volume.index(i1, j, k)]) - s[volume.index(i0, j, k)]) * inv_2h.x),
            float((double(s[volume.index(i, j1, k)]) - s[volume.index(i, j0, k)]) * inv_2h.y),
            float((double(s[volume.index(i, j, k1)]) - s[volume.index(i, j, k0)]) * inv_2h.z));
      }
    }
  });
  return g;
}

double gradient_threshold(const Volume& volume) {
  // A constant volume has width 0; the smallest positive double still marks
  // its zero gradients as "no normal".
  return std::max(1e-6 * data_range(volume).width(), std::numeric_limits<double>::min());
}

}  // namespace lamina
