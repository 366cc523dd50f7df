// Single cells and small random grids against the topology of the trilinear
// interpolant found by resampling (trilinear_truth.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "lamina/surface/cell_topology.h"
#include "lamina/surface/isosurface.h"
#include "lamina/surface/mesh_topology.h"
#include "surface/trilinear_truth.h"

namespace lamina {
namespace {

mesh_topology extract_topology(const std::vector<double>& values, glm::ivec3 n, int threads = 1) {
  isosurface_params params;
  params.isovalues = {0.0};
  params.threads = threads;
  const surface_mesh mesh = extract_isosurface(test::float_grid(values, n), params);
  return measure_topology(mesh.positions, mesh.triangles);
}

// The Marching Cubes class of a corner pattern: the least pattern among its
// images under the cube's 48 symmetries and the swap of inside and outside.
int marching_cubes_class(uint8_t inside) {
  int best = 256;
  const int axes[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& perm : axes)
    for (int flip = 0; flip < 8; ++flip)
      for (int swap = 0; swap < 2; ++swap) {
        int image = 0;
        for (int c = 0; c < 8; ++c) {
          if (!((inside >> c) & 1)) continue;
          int d = 0;
          for (int a = 0; a < 3; ++a) d |= (((c >> perm[a]) & 1) ^ ((flip >> a) & 1)) << a;
          image |= 1 << d;
        }
        if (swap) image = ~image & 0xff;
        best = std::min(best, image);
      }
  return best;
}

// Corner values with magnitudes over two and a half decades, so that tunnels
// and every face test outcome occur; the signs are random, or half of the time
// those of Marching Cubes cases 7, 10, 12 and 13 (where tunnels are rarest).
std::array<double, 8> random_cell(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> exponent(-3, 3), coin(0, 1);
  const uint8_t rare[4] = {0x3c, 0x1e, 0x69, 0x16};
  const int pick = int(coin(rng) * 8);
  std::array<double, 8> v;
  for (int c = 0; c < 8; ++c) {
    const bool inside = pick < 4 ? (rare[pick] >> c) & 1 : coin(rng) < 0.5;
    v[c] = (inside ? 1 : -1) * std::exp(exponent(rng));
  }
  return v;
}

TEST(CellTopology, EveryConfigurationTriangulates) {
  // Every inside pattern with every face outcome builds (no open loop) and its
  // triangles use only cut edges and its own extra vertices. (The interior
  // outcomes that occur are met by the random cells below.)
  for (uint32_t key = 0; key < (1u << 14); ++key) {
    cell_config config;
    config.inside = uint8_t(key & 0xff);
    config.face_join = uint8_t((key >> 8) & 0x3f) & ambiguous_faces(config.inside);
    config.interior = uint8_t(key >> 14);
    if (config.key() != key) continue;
    const cell_triangulation t = build_cell_triangulation(config);
    for (int s = 0; s < t.triangle_count; ++s)
      for (uint8_t v : t.triangles[s]) {
        if (v >= kCellEdges) {
          ASSERT_LT(v - kCellEdges, t.extra_count);
          continue;
        }
        const bool a = (config.inside >> kEdgeCorners[v][0]) & 1, b = (config.inside >> kEdgeCorners[v][1]) & 1;
        ASSERT_NE(a, b) << "key " << key << " uses uncut edge " << int(v);
      }
  }
}

TEST(CellTopology, SingleCellsMatchTheTrilinearInterpolant) {
  // Random cells are sorted by the facts that decide their triangulation
  // (corner sides, face decider, interior joins: cell_config); two cells of
  // every configuration met (eight where the interior joins decide) in 300000 are built as single cells and compared
  // with their own resampled ground truth. Cells with a saddle too close to
  // the isovalue for the fine grid to resolve are passed over (near_tie), and
  // so are the few where two resolutions still disagree.
  std::mt19937_64 rng(33);
  std::map<uint32_t, int> tried;
  std::map<std::array<int64_t, 3>, int> kinds;  // (Marching Cubes class, components, chi)
  int compared = 0;
  for (int trial = 0; trial < 300000; ++trial) {
    const auto cell = random_cell(rng);
    cell_config config;
    for (int c = 0; c < 8; ++c) config.inside |= uint8_t((cell[c] >= 0) << c);
    config.face_join = face_joins(cell.data(), config.inside);
    if (triangulation_of(config).needs_interior) config.interior = interior_joins(cell.data());
    int& count = tried[config.key()];
    if (count >= (config.interior ? 8 : 2) || test::near_tie(cell.data(), 0.01)) continue;
    const std::vector<double> values(cell.begin(), cell.end());
    const auto coarse = test::resampled_topology(values, {2, 2, 2}, 12);
    const auto fine = test::resampled_topology(values, {2, 2, 2}, 20);
    if (!(coarse == fine)) continue;
    ++count;
    ++compared;
    const mesh_topology mesh = extract_topology(values, {2, 2, 2});
    ASSERT_EQ(mesh.components, fine.components) << "trial " << trial << " key " << config.key();
    ASSERT_EQ(mesh.euler_characteristic(), fine.euler_characteristic) << "trial " << trial << " key " << config.key();
    EXPECT_EQ(mesh.nonmanifold_edges, 0);
    EXPECT_EQ(mesh.misoriented_edges, 0);
    EXPECT_EQ(mesh.degenerate_triangles, 0);
    kinds[{marching_cubes_class(config.inside), mesh.components, mesh.euler_characteristic()}]++;
  }
  EXPECT_GT(compared, 1200);
  std::set<int> classes, tunnel_classes;
  for (const auto& [kind, n] : kinds) {
    classes.insert(int(kind[0]));
    if (kind[2] < kind[1]) tunnel_classes.insert(int(kind[0]));  // a component with chi 0: a tube
    std::printf("class %3lld components %lld chi %lld: %d cells\n", (long long)kind[0], (long long)kind[1],
                (long long)kind[2], n);
  }
  // 14 classes: the cube's reflections make Marching Cubes cases 11 and 14 one.
  EXPECT_EQ(classes.size(), 14u);
  // Tunnels (a tube through the cell, chi 0) occur in Marching Cubes classes 4, 6, 7, 10, 12 and 13;
  // those of 4, 6, 10 and 12 are wide enough to be resolved by the fine grid.
  EXPECT_GE(tunnel_classes.size(), 4u);
}


TEST(CellTopology, EveryTunnelClassMakesItsTunnel) {
  // The Marching Cubes 33 sub-cases with a tunnel (4.1.2, 6.1.2, 7.4.2,
  // 10.1.2, 12.1.2, 13.5.2; 13.3 and 13.4 hold one too): for each class, cells
  // of its sign pattern (and of the complement) drawn until one has a tube
  // (a component with Euler characteristic 0). Each such cell is judged by the
  // ground truth at two resolutions fine enough for narrow tunnels. Random
  // cells of case 13 with a tube all have a saddle within 0.002 of the
  // isovalue; its cell is one a search widened (multiplicative steps that
  // keep the tube and raise the least saddle margin to 0.0039).
  struct tunnel_class {
    const char* name;
    uint8_t pattern;  // a corner pattern of the class (bit c: corner c inside)
    std::vector<double> cell;  // a cell of the sub-case, or empty: random cells
  };
  const tunnel_class classes[] = {
      {"4.1.2", 0x81, {}},  {"6.1.2", 0x83, {}},  {"7.4.2", 0x16, {}}, {"10.1.2", 0x3c, {}}, {"12.1.2", 0x1e, {}},
      {"13.5.2", 0x69, {8.6464, -7.5986, -7.2525, 0.2228, -0.6269, 0.6927, 0.6843, -0.6258}}};
  std::mt19937_64 rng(412);
  std::uniform_real_distribution<double> exponent(-3, 3);
  for (const tunnel_class& c : classes) {
    int found = 0;
    const int wanted = c.cell.empty() ? 3 : 1;
    for (int trial = 0; trial < 200000 && found < wanted; ++trial) {
      const bool complement = trial % 2;
      std::vector<double> values = c.cell;
      if (values.empty()) {
        values.resize(8);
        for (int corner = 0; corner < 8; ++corner) {
          const bool inside = ((c.pattern >> corner) & 1) != complement;
          values[size_t(corner)] = (inside ? 1 : -1) * std::exp(exponent(rng));
        }
      }
      if (test::near_tie(values.data(), 0.002)) continue;
      const mesh_topology mesh = extract_topology(values, {2, 2, 2});
      if (mesh.euler_characteristic() >= mesh.components) continue;  // no tube proposed
      const auto coarse = test::resampled_topology(values, {2, 2, 2}, 40);
      const auto fine = test::resampled_topology(values, {2, 2, 2}, 80);
      if (!(coarse == fine)) continue;  // a tunnel too narrow for the resampling
      ASSERT_EQ(mesh.components, fine.components) << c.name << " trial " << trial;
      ASSERT_EQ(mesh.euler_characteristic(), fine.euler_characteristic) << c.name << " trial " << trial;
      EXPECT_EQ(mesh.nonmanifold_edges, 0);
      EXPECT_EQ(mesh.degenerate_triangles, 0);
      ++found;
    }
    EXPECT_EQ(found, wanted) << "no resolvable tunnel cell of Marching Cubes 33 case " << c.name;
  }
}

TEST(CellTopology, TunnelsThatTheMeshDoesNotMakeAreNotThere) {
  // The converse on the same classes: cells whose mesh has no tube, where
  // the ground truth finds one at two resolutions, would be missed tunnels.
  const uint8_t patterns[] = {0x81, 0x83, 0x16, 0x3c, 0x1e, 0x69};
  std::mt19937_64 rng(413);
  std::uniform_real_distribution<double> exponent(-3, 3);
  int compared = 0;
  for (uint8_t pattern : patterns)
    for (int trial = 0; trial < 250; ++trial) {
      std::vector<double> values(8);
      for (int corner = 0; corner < 8; ++corner)
        values[size_t(corner)] = (((pattern >> corner) & 1) != (trial % 2) ? 1 : -1) * std::exp(exponent(rng));
      if (test::near_tie(values.data(), 0.01)) continue;
      const auto truth = test::resampled_topology(values, {2, 2, 2}, 16);
      if (!(truth == test::resampled_topology(values, {2, 2, 2}, 24))) continue;
      const mesh_topology mesh = extract_topology(values, {2, 2, 2});
      ASSERT_EQ(mesh.components, truth.components) << "pattern " << int(pattern) << " trial " << trial;
      ASSERT_EQ(mesh.euler_characteristic(), truth.euler_characteristic) << "pattern " << int(pattern);
      ++compared;
    }
  EXPECT_GT(compared, 600);
}

}  // namespace
}  // namespace lamina
