#include "surface/trilinear_truth.h"

#include <cmath>
#include <cstring>
#include <numeric>

namespace lamina::test {

namespace {

struct disjoint_sets {
  std::vector<int64_t> parent;
  explicit disjoint_sets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int64_t find(int64_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  }
  void join(int64_t a, int64_t b) { parent[find(a)] = find(b); }
};

}  // namespace

Volume float_grid(const std::vector<double>& values, glm::ivec3 n) {
  Volume volume;
  volume.dims = n;
  volume.type = VoxelType::f32;
  std::vector<uint8_t> bytes(values.size() * sizeof(float));
  for (size_t i = 0; i < values.size(); ++i) {
    const float v = float(values[i]);
    std::memcpy(bytes.data() + i * sizeof(float), &v, sizeof(float));
  }
  volume.voxels = VoxelBuffer(std::move(bytes));
  volume.source = "test grid";
  update_stored_range(volume);
  return volume;
}

trilinear_topology resampled_topology(const std::vector<double>& values, glm::ivec3 n, int r) {
  const glm::i64vec3 m = (glm::i64vec3(n) - int64_t(1)) * int64_t(r) + int64_t(1);
  const int64_t count = m.x * m.y * m.z;
  auto sample = [&](int64_t i, int64_t j, int64_t k) {
    double v = values[size_t(i + n.x * (j + int64_t(n.y) * k))];
    return v == 0 ? 1e-200 : v;
  };
  // Step 1: the fine points' sides.
  std::vector<uint8_t> inside(static_cast<size_t>(count));
  for (int64_t k = 0; k < m.z; ++k)
    for (int64_t j = 0; j < m.y; ++j)
      for (int64_t i = 0; i < m.x; ++i) {
        const int64_t ci = std::min<int64_t>(i / r, n.x - 2), cj = std::min<int64_t>(j / r, n.y - 2),
                      ck = std::min<int64_t>(k / r, n.z - 2);
        const double x = double(i - ci * r) / r, y = double(j - cj * r) / r, z = double(k - ck * r) / r;
        double f = 0;
        for (int c = 0; c < 8; ++c) {
          const int dx = c & 1, dy = (c >> 1) & 1, dz = c >> 2;
          f += (dx ? x : 1 - x) * (dy ? y : 1 - y) * (dz ? z : 1 - z) * sample(ci + dx, cj + dy, ck + dz);
        }
        inside[size_t(i + m.x * (j + m.y * k))] = f >= 0;
      }
  auto at = [&](int64_t i, int64_t j, int64_t k) { return inside[size_t(i + m.x * (j + m.y * k))] != 0; };
  auto on_boundary = [&](int axis, int64_t v) { return v == 0 || v == m[axis] - 1; };
  // Step 2: components of both sides (6-adjacency) and the cells of P's cubical complex.
  disjoint_sets sets{static_cast<size_t>(count)};
  int64_t chi_p = 0, chi_boundary = 0;
  for (int64_t k = 0; k < m.z; ++k)
    for (int64_t j = 0; j < m.y; ++j)
      for (int64_t i = 0; i < m.x; ++i) {
        const glm::i64vec3 p(i, j, k);
        const bool s = at(i, j, k);
        const int64_t id = i + m.x * (j + m.y * k);
        const bool boundary_point = on_boundary(0, i) || on_boundary(1, j) || on_boundary(2, k);
        if (s) {
          ++chi_p;
          chi_boundary += boundary_point;
        }
        for (int a = 0; a < 3; ++a) {
          if (p[a] + 1 >= m[a]) continue;
          glm::i64vec3 q = p;
          q[a] += 1;
          const bool t = at(q.x, q.y, q.z);
          if (t == s) sets.join(id, q.x + m.x * (q.y + m.y * q.z));
          if (s && t) {
            --chi_p;
            // An edge lies on the box's boundary when a coordinate across it is at the boundary.
            if (on_boundary((a + 1) % 3, p[(a + 1) % 3]) || on_boundary((a + 2) % 3, p[(a + 2) % 3])) --chi_boundary;
          }
        }
        // Squares with p as their lowest corner, in each axis plane.
        for (int a = 0; a < 3; ++a) {
          const int b = (a + 1) % 3, c = (a + 2) % 3;  // the square spans b and c, normal a
          if (p[b] + 1 >= m[b] || p[c] + 1 >= m[c]) continue;
          bool all = s;
          for (int corner = 1; corner < 4 && all; ++corner) {
            glm::i64vec3 q = p;
            q[b] += corner & 1;
            q[c] += corner >> 1;
            all = at(q.x, q.y, q.z);
          }
          if (!all) continue;
          ++chi_p;
          if (on_boundary(a, p[a])) ++chi_boundary;
        }
        if (i + 1 < m.x && j + 1 < m.y && k + 1 < m.z) {
          bool all = s;
          for (int corner = 1; corner < 8 && all; ++corner) all = at(i + (corner & 1), j + ((corner >> 1) & 1), k + (corner >> 2));
          if (all) --chi_p;
        }
      }
  int64_t inside_parts = 0, outside_parts = 0;
  for (int64_t id = 0; id < count; ++id)
    if (sets.find(id) == id) (inside[size_t(id)] ? inside_parts : outside_parts) += 1;
  trilinear_topology truth;
  if (inside_parts > 0 && outside_parts > 0) truth.components = inside_parts + outside_parts - 1;
  truth.euler_characteristic = 2 * chi_p - chi_boundary;
  return truth;
}

bool near_tie(const double v[8], double margin) {
  auto square = [&](double a, double d, double b, double c) {
    const double k = a + d - b - c;
    return k != 0 && std::abs(a * d - b * c) / (k * k) < margin;
  };
  const int faces[6][4] = {{0, 6, 2, 4}, {1, 7, 3, 5}, {0, 5, 1, 4}, {2, 7, 3, 6}, {0, 3, 1, 2}, {4, 7, 5, 6}};
  // A square's saddle matters where its corners alternate in sign.
  auto alternating = [](double a, double d, double b, double c) { return a * d > 0 && b * c > 0 && a * b < 0; };
  for (const auto& f : faces)
    if (alternating(v[f[0]], v[f[1]], v[f[2]], v[f[3]]) && square(v[f[0]], v[f[1]], v[f[2]], v[f[3]])) return true;
  for (int s = 1; s < 64; ++s) {
    const double t = s / 64.0;
    auto w = [&](int q) { return (1 - t) * v[q] + t * v[q + 4]; };
    if (alternating(w(0), w(3), w(1), w(2)) && square(w(0), w(3), w(1), w(2))) return true;
  }
  return false;
}

}  // namespace lamina::test
