#include "lamina/render/footprint.h"

#include <algorithm>
#include <cmath>
#include <glm/exponential.hpp>
#include <glm/geometric.hpp>
#include <numbers>

namespace lamina {

namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

}  // namespace

double gaussian_mass_inside(double radius) {
  // P(chi^2_3 <= R^2) = erf(R / sqrt 2) - sqrt(2 / pi) R exp(-R^2 / 2).
  return std::erf(radius / std::numbers::sqrt2) -
         std::sqrt(2.0 / std::numbers::pi) * radius * std::exp(-0.5 * radius * radius);
}

double integrated_kernel(double r, double zeta) {
  const double R = kSplatRadius;
  if (r >= R) return 0;
  const double m = std::sqrt(R * R - r * r);
  if (zeta <= -m) return 0;
  return std::exp(-0.5 * r * r) * (normal_cdf(std::min(zeta, m)) - normal_cdf(-m)) / gaussian_mass_inside(R);
}

KernelTable make_kernel_table(int radial, int depth) {
  KernelTable table;
  table.radial = std::max(radial, 2);
  table.depth = std::max(depth, 2);
  table.values.resize(size_t(table.radial) * size_t(table.depth));
  const double R = kSplatRadius;
  for (int j = 0; j < table.depth; ++j)
    for (int i = 0; i < table.radial; ++i)
      table.values[size_t(j) * size_t(table.radial) + size_t(i)] =
          float(integrated_kernel(i * R / (table.radial - 1), -R + 2 * R * j / (table.depth - 1)));
  return table;
}

ScreenFootprint screen_footprint(const glm::dmat3& v, double det_j, double voxel_volume) {
  // Column-major: v[column][row]. A = the image block, b = the image rows of the depth column.
  const double axx = v[0][0], axy = v[1][0], ayy = v[1][1];
  const glm::dvec2 b(v[2][0], v[2][1]);
  const double det_a = std::max(axx * ayy - axy * axy, 1e-300);
  ScreenFootprint f;
  f.conic = glm::dvec3(ayy, -axy, axx) / det_a;
  f.depth_slope = {f.conic.x * b.x + f.conic.y * b.y, f.conic.y * b.x + f.conic.z * b.y};
  f.depth_sigma = std::sqrt(std::max(v[2][2] - glm::dot(b, f.depth_slope), 1e-6 * v[2][2]));
  f.weight = voxel_volume * det_j / (2 * std::numbers::pi * std::sqrt(det_a));
  f.half_size = kSplatRadius * glm::sqrt(glm::dvec2(axx, ayy));
  return f;
}

std::vector<Splat> classify_splats(const Volume& volume, const std::vector<float>& values, const TransferTable& table) {
  std::vector<Splat> splats;
  const glm::dvec3 s = volume.spacing;
  for (int k = 0; k < volume.dims.z; ++k)
    for (int j = 0; j < volume.dims.y; ++j)
      for (int i = 0; i < volume.dims.x; ++i) {
        const glm::vec4 entry = table_entry(table, values[volume.index(i, j, k)]);
        if (!(entry.w > 0)) continue;
        // Samples are cell-centred (SPEC 1).
        const glm::vec3 position(glm::dvec3(i + 0.5, j + 0.5, k + 0.5) * s);
        splats.push_back({position, entry.w, glm::vec3(entry)});
      }
  return splats;
}

std::vector<FieldBlock> field_blocks(const Volume& volume, const std::vector<float>& values,
                                     const TransferTable& table) {
  const OpacityPrefix prefix = make_opacity_prefix(table);
  const glm::ivec3 n = volume.dims;
  // Cell c along an axis spans voxels clamp(c - 1) and clamp(c), c in [0, n]:
  // cells 0 and n are the half cells between the outermost samples and the
  // faces, where the clamped field is constant along that axis.
  const glm::ivec3 cells = n + 1;
  const auto clamped = [](int c, int size) { return std::clamp(c, 0, size - 1); };
  std::vector<uint8_t> visible(size_t(cells.x) * size_t(cells.y) * size_t(cells.z), 0);
  for (int k = 0; k < cells.z; ++k)
    for (int j = 0; j < cells.y; ++j)
      for (int i = 0; i < cells.x; ++i) {
        float lo = INFINITY, hi = -INFINITY;
        for (int c = 0; c < 8; ++c) {
          const float v = values[volume.index(clamped(i - 1 + (c & 1), n.x), clamped(j - 1 + ((c >> 1) & 1), n.y),
                                              clamped(k - 1 + (c >> 2), n.z))];
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
        visible[(size_t(k) * size_t(cells.y) + size_t(j)) * size_t(cells.x) + size_t(i)] =
            !is_transparent(prefix, lo, hi);
      }
  // Voxel i is a corner of cells i and i + 1: is any of its cells visible?
  const auto needed = [&](int i, int j, int k) {
    for (int c = 0; c < 8; ++c)
      if (visible[(size_t(k + (c >> 2)) * size_t(cells.y) + size_t(j + ((c >> 1) & 1))) * size_t(cells.x) +
                  size_t(i + (c & 1))])
        return true;
    return false;
  };
  std::vector<FieldBlock> blocks;
  for (int k = 0; k < n.z; k += 2)
    for (int j = 0; j < n.y; j += 2)
      for (int i = 0; i < n.x; i += 2) {
        FieldBlock b;
        b.origin = glm::vec3(i, j, k);
        bool any = false;
        for (int c = 0; c < 8; ++c) {
          const int x = i + (c & 1), y = j + ((c >> 1) & 1), z = k + (c >> 2);
          if (x >= n.x || y >= n.y || z >= n.z) continue;
          any = any || needed(x, y, z);
          b.values[c >> 2][c & 3] = values[volume.index(x, y, z)];
        }
        if (any) blocks.push_back(b);
      }
  return blocks;
}

int64_t block_kernels(const Volume& volume, const std::vector<FieldBlock>& blocks) {
  int64_t count = 0;
  for (const FieldBlock& b : blocks) {
    const glm::ivec3 o(b.origin);
    count += int64_t(std::min(2, volume.dims.x - o.x)) * std::min(2, volume.dims.y - o.y) * std::min(2, volume.dims.z - o.z);
  }
  return count;
}

double field_kernel(const glm::dvec3& p, const glm::ivec3& index, const glm::ivec3& dims) {
  double w = 1;
  for (int a = 0; a < 3; ++a) {
    if (index[a] < 0 || index[a] >= dims[a]) return 0;
    const double u = p[a] - (index[a] + 0.5);
    // Towards a face the voxel lies on, its kernel is 1 up to the face (half a voxel away) and 0 beyond.
    const bool on_face = u < 0 ? index[a] == 0 : index[a] == dims[a] - 1;
    w *= on_face ? (std::abs(u) <= 0.5 ? 1.0 : 0.0) : std::max(0.0, 1 - std::abs(u));
  }
  return w;
}

}  // namespace lamina
