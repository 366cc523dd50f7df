// Whole grids: topology against the resampled trilinear interpolant, closed
// surfaces, accuracy on a sphere, world placement, threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <random>

#include "lamina/surface/isosurface.h"
#include "lamina/surface/mesh_topology.h"
#include "surface/trilinear_truth.h"
#include "lamina/volume/phantoms.h"

namespace lamina {
namespace {

surface_mesh extract(const Volume& volume, double iso, int threads = 1) {
  isosurface_params params;
  params.isovalues = {iso};
  params.threads = threads;
  return extract_isosurface(volume, params);
}

void expect_closed(const surface_mesh& mesh, const std::string& what) {
  const mesh_topology t = measure_topology(mesh.positions, mesh.triangles);
  EXPECT_GT(t.triangles, 0) << what;
  EXPECT_EQ(t.boundary_edges, 0) << what;
  EXPECT_EQ(t.nonmanifold_edges, 0) << what;
  EXPECT_EQ(t.misoriented_edges, 0) << what;
  EXPECT_EQ(t.degenerate_triangles, 0) << what;
  EXPECT_EQ(t.vertices, int64_t(mesh.positions.size())) << what << ": unused vertices";
}

// Values f(i, j, k) on an n^3 grid.
template <typename F>
std::vector<double> sampled(glm::ivec3 n, F f) {
  std::vector<double> v(size_t(n.x) * n.y * n.z);
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) v[size_t(i + n.x * (j + n.y * k))] = f(i, j, k);
  return v;
}

// Redraws a corner of each cell of a size^3 grid whose saddle the
// resampling cannot resolve (test::near_tie) until no cell has one, for at
// most 20 sweeps; returns whether none is left.
bool redraw_near_ties(std::vector<double>& values, int size, double margin, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> value(-1, 1);
  bool tie = true;
  for (int sweep = 0; sweep < 20 && tie; ++sweep) {
    tie = false;
    for (int k = 0; k + 1 < size; ++k)
      for (int j = 0; j + 1 < size; ++j)
        for (int i = 0; i + 1 < size; ++i) {
          double v[8];
          size_t at[8];
          for (int c = 0; c < 8; ++c) at[c] = size_t(i + (c & 1) + size * (j + ((c >> 1) & 1) + size * (k + (c >> 2))));
          while (true) {
            for (int c = 0; c < 8; ++c) v[c] = values[at[c]];
            if (!test::near_tie(v, margin)) break;
            values[at[rng() % 8]] = value(rng);
            tie = true;
          }
        }
  }
  return !tie;
}

TEST(Isosurface, RandomGridsMatchTheTrilinearInterpolant) {
  // Random grids of 5^3 and 6^3 samples, each against its
  // resampled ground truth (cells whose saddle the resampling cannot resolve
  // have a corner drawn again).
  std::mt19937_64 rng(30);
  std::uniform_real_distribution<double> value(-1, 1);
  int compared = 0, unresolved = 0;
  while (compared < 400) {
    const int size = 5 + compared % 2;
    const glm::ivec3 n(size);
    std::vector<double> values = sampled(n, [&](int, int, int) { return value(rng); });
    // Redraw a corner of any cell whose saddle the resampling cannot resolve.
    if (!redraw_near_ties(values, size, 0.01, rng)) continue;
    auto truth = test::resampled_topology(values, n, 12);
    const surface_mesh mesh = extract(test::float_grid(values, n), 0.0);
    const mesh_topology t = measure_topology(mesh.positions, mesh.triangles);
    if (t.components != truth.components || t.euler_characteristic() != truth.euler_characteristic) {
      // A disagreement is judged at twice the resolution; a truth that moves with it was unresolved.
      const auto finer = test::resampled_topology(values, n, 24);
      if (!(finer == truth)) {
        ++unresolved;
        continue;
      }
    }
    ASSERT_EQ(t.components, truth.components) << "grid " << compared << " (" << size << "^3)";
    ASSERT_EQ(t.euler_characteristic(), truth.euler_characteristic) << "grid " << compared << " (" << size << "^3)";
    ASSERT_EQ(t.nonmanifold_edges, 0);
    ASSERT_EQ(t.misoriented_edges, 0);
    ASSERT_EQ(t.degenerate_triangles, 0);
    ++compared;
  }
  EXPECT_EQ(compared, 400);
  EXPECT_LT(unresolved, 8);
}

TEST(Isosurface, RandomGridsOfEverySizeUpTo17CubedMatchTheTrilinearInterpolant) {
  // Thousands of random grids, 5^3 to 17^3 samples (fewer of the larger
  // ones), each against its own resampled ground truth at r fine steps per
  // cell. A cell whose saddle is too close to the isovalue for r steps to
  // resolve has a corner drawn again (a grid that still has one after a few
  // sweeps is passed over); a disagreement is judged again at 2r, and where
  // the truth moves with the resolution it was unresolved.
  std::mt19937_64 rng(517);
  std::uniform_real_distribution<double> value(-1, 1);
  int compared = 0, unresolved = 0, passed_over = 0;
  for (int size = 5; size <= 17; ++size) {
    const int r = 6;
    const int grids = size == 5 ? 1400 : size == 6 ? 300 : size == 7 ? 200 : size == 8 ? 100 : size <= 11 ? 12 : 3;
    const glm::ivec3 n(size);
    for (int g = 0; g < grids; ++g) {
      std::vector<double> values = sampled(n, [&](int, int, int) { return value(rng); });
      if (!redraw_near_ties(values, size, 0.01, rng)) {
        ++passed_over;
        continue;
      }
      auto truth = test::resampled_topology(values, n, r);
      const surface_mesh mesh = extract(test::float_grid(values, n), 0.0);
      const mesh_topology t = measure_topology(mesh.positions, mesh.triangles);
      if (t.components != truth.components || t.euler_characteristic() != truth.euler_characteristic) {
        const auto finer = test::resampled_topology(values, n, 2 * r);
        if (!(finer == truth)) {
          ++unresolved;
          continue;
        }
      }
      ASSERT_EQ(t.components, truth.components) << size << "^3 grid " << g;
      ASSERT_EQ(t.euler_characteristic(), truth.euler_characteristic) << size << "^3 grid " << g;
      ASSERT_EQ(t.nonmanifold_edges, 0);
      ASSERT_EQ(t.degenerate_triangles, 0);
      ++compared;
    }
  }
  std::printf("%d grids compared, %d unresolved, %d passed over\n", compared, unresolved, passed_over);
  EXPECT_GT(compared, 1850);
  EXPECT_LT(unresolved, compared / 12);
}

TEST(Isosurface, ClosedSurfacesHaveNoBoundaryNoNonManifoldEdgeNoDegenerateTriangle) {
  const glm::ivec3 n(40);
  const auto sphere = sampled(n, [](int i, int j, int k) { return 15.3 - glm::length(glm::dvec3(i, j, k) - 19.7); });
  const surface_mesh s = extract(test::float_grid(sphere, n), 0.0);
  expect_closed(s, "sphere");
  const mesh_topology st = measure_topology(s.positions, s.triangles);
  EXPECT_EQ(st.components, 1);
  EXPECT_EQ(st.euler_characteristic(), 2);

  const auto torus = sampled(n, [](int i, int j, int k) {
    const glm::dvec3 p = glm::dvec3(i, j, k) - 19.6;
    const double ring = std::hypot(p.x, p.y) - 12.2;
    return 5.1 - std::hypot(ring, p.z);
  });
  const surface_mesh t = extract(test::float_grid(torus, n), 0.0);
  expect_closed(t, "torus");
  const mesh_topology tt = measure_topology(t.positions, t.triangles);
  EXPECT_EQ(tt.components, 1);
  EXPECT_EQ(tt.euler_characteristic(), 0);

  // Integers in {-2..2} at isovalue 0: a fifth of the samples equal the
  // isovalue; padded with -2 so every surface closes.
  std::mt19937_64 rng(2);
  std::uniform_int_distribution<int> digit(-2, 2);
  for (int trial = 0; trial < 40; ++trial) {
    const glm::ivec3 m(14);
    const auto field = sampled(m, [&](int i, int j, int k) {
      const bool border = i == 0 || j == 0 || k == 0 || i == m.x - 1 || j == m.y - 1 || k == m.z - 1;
      return border ? -2.0 : double(digit(rng));
    });
    const surface_mesh mesh = extract(test::float_grid(field, m), 0.0);
    expect_closed(mesh, "integer field " + std::to_string(trial));
    // A closed orientable surface: chi even, per component at most 2.
    const mesh_topology ft = measure_topology(mesh.positions, mesh.triangles);
    EXPECT_EQ(ft.euler_characteristic() % 2, 0);
    EXPECT_LE(ft.euler_characteristic(), 2 * ft.components);
  }
}

TEST(Isosurface, SamplesEqualToTheIsovalueLeaveNoHole) {
  // A plane through a whole layer of samples, and a cube of samples equal to
  // the isovalue in a field that is 0 inside: closed, nothing degenerate.
  const glm::ivec3 n(12);
  const auto layer = sampled(n, [](int i, int j, int k) {
    const bool border = i == 0 || j == 0 || k == 0 || i == 11 || j == 11 || k == 11;
    return border ? -1.0 : (k <= 6 ? double(6 - k) : -1.0) * 0.5;
  });
  expect_closed(extract(test::float_grid(layer, n), 0.0), "layer equal to the isovalue");
  const auto plateau = sampled(n, [](int i, int j, int k) {
    const bool in = i >= 3 && i <= 8 && j >= 3 && j <= 8 && k >= 3 && k <= 8;
    return in ? 0.0 : -1.0;
  });
  const surface_mesh p = extract(test::float_grid(plateau, n), 0.0);
  expect_closed(p, "plateau equal to the isovalue");
  const mesh_topology pt = measure_topology(p.positions, p.triangles);
  EXPECT_EQ(pt.components, 1);
  EXPECT_EQ(pt.euler_characteristic(), 2);
}

struct sphere_errors {
  double max_distance = 0;   // in voxels
  double mean_angle = 0;     // degrees
};

// A sphere's signed distance (positive inside) of radius 0.4 n voxels, off-centre,
// in a volume with spacing h and a rotated frame; errors measured in world space.
sphere_errors sphere_sdf_errors(int n) {
  const double h = 0.7;
  Volume volume;
  volume.dims = glm::ivec3(n);
  volume.spacing = glm::dvec3(h);
  volume.origin = glm::dvec3(3, -2, 5);
  const double a = 0.3;
  volume.direction = glm::dmat3(glm::dvec3(std::cos(a), std::sin(a), 0), glm::dvec3(-std::sin(a), std::cos(a), 0),
                                glm::dvec3(0, 0, 1));
  const double radius = 0.4 * n * h;
  const glm::dvec3 centre_local = (glm::dvec3(n) * 0.5 + glm::dvec3(0.13, -0.21, 0.07)) * h;
  const auto values = sampled(glm::ivec3(n), [&](int i, int j, int k) {
    const glm::dvec3 p = (glm::dvec3(i, j, k) + 0.5) * h;
    return radius - glm::length(p - centre_local);
  });
  const Volume base = test::float_grid(values, glm::ivec3(n));
  volume.type = base.type;
  volume.voxels = base.voxels;
  volume.stored_range = base.stored_range;
  const surface_mesh mesh = extract(volume, 0.0, 2);
  const glm::dvec3 centre = volume.origin + volume.direction * centre_local;
  sphere_errors e;
  double angle_sum = 0;
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const glm::dvec3 d = glm::dvec3(mesh.positions[v]) - centre;
    e.max_distance = std::max(e.max_distance, std::abs(glm::length(d) - radius) / h);
    // atan2 of sine and cosine: acos near 1 would drown the angle in the normal's float rounding.
    const glm::dvec3 u = glm::normalize(d), m(mesh.normals[v]);
    angle_sum += std::atan2(glm::length(glm::cross(u, m)), glm::dot(u, m)) * 180 / M_PI;
  }
  e.mean_angle = angle_sum / double(mesh.positions.size());
  return e;
}

TEST(Isosurface, SphereDistanceFieldIsAccurateAndConvergesQuadratically) {
  const sphere_errors e32 = sphere_sdf_errors(32), e64 = sphere_sdf_errors(64), e128 = sphere_sdf_errors(128);
  EXPECT_LT(e64.max_distance, 0.006);
  EXPECT_LT(e64.mean_angle, 0.02);
  // In the volume's own units (voxels / n), both errors fall about 4x per doubling.
  const double d32 = e32.max_distance / 32, d64 = e64.max_distance / 64, d128 = e128.max_distance / 128;
  EXPECT_GT(d32 / d64, 3.0) << d32 << " " << d64;
  EXPECT_GT(d64 / d128, 3.0) << d64 << " " << d128;
  EXPECT_GT(e32.mean_angle / e64.mean_angle, 3.0) << e32.mean_angle << " " << e64.mean_angle;
  EXPECT_GT(e64.mean_angle / e128.mean_angle, 3.0) << e64.mean_angle << " " << e128.mean_angle;
  std::printf("max distance (voxels) %g %g %g, mean normal error (degrees) %g %g %g\n", e32.max_distance,
              e64.max_distance, e128.max_distance, e32.mean_angle, e64.mean_angle, e128.mean_angle);
}

TEST(Isosurface, OneAndManyThreadsGiveTheSameBytes) {
  PhantomParams phantom;
  phantom.dims = glm::ivec3(61, 47, 53);
  const Volume volume = make_marschner_lobb(phantom);
  isosurface_params params;
  params.isovalues = {0.3, 0.5, 0.7};
  params.threads = 1;
  const surface_mesh one = extract_isosurface(volume, params);
  params.threads = 5;
  const surface_mesh many = extract_isosurface(volume, params);
  ASSERT_GT(one.triangles.size(), 1000u);
  ASSERT_EQ(one.positions.size(), many.positions.size());
  ASSERT_EQ(one.triangles.size(), many.triangles.size());
  EXPECT_EQ(std::memcmp(one.positions.data(), many.positions.data(), one.positions.size() * sizeof(glm::vec3)), 0);
  EXPECT_EQ(std::memcmp(one.normals.data(), many.normals.data(), one.normals.size() * sizeof(glm::vec3)), 0);
  EXPECT_EQ(std::memcmp(one.triangles.data(), many.triangles.data(), one.triangles.size() * 12), 0);
  EXPECT_EQ(one.surface_first_triangle, many.surface_first_triangle);
  ASSERT_EQ(one.surface_first_triangle.size(), 4u);
}

TEST(Isosurface, FaceNormalsAgreeWithTheGradientAndTheWinding) {
  // Triangles are wound counter-clockwise seen from outside, so the face
  // normals and the gradient normals point the same way.
  PhantomParams phantom;
  phantom.dims = glm::ivec3(48);
  const Volume volume = make_gaussian_blob(phantom);
  isosurface_params params;
  params.isovalues = {0.4};
  const surface_mesh gradient = extract_isosurface(volume, params);
  params.normals = surface_normals::faces;
  const surface_mesh faces = extract_isosurface(volume, params);
  ASSERT_EQ(gradient.normals.size(), faces.normals.size());
  double worst = 1;
  for (size_t v = 0; v < faces.normals.size(); ++v)
    worst = std::min(worst, double(glm::dot(gradient.normals[v], faces.normals[v])));
  EXPECT_GT(worst, 0.95);
}

TEST(Isosurface, RescaleAndTypesGiveTheDataValueSurface) {
  // u8 stored with slope -2 and intercept 100: data >= 60 is stored <= 20.
  const glm::ivec3 n(16);
  Volume volume;
  volume.dims = n;
  volume.type = VoxelType::u8;
  volume.rescale_slope = -2;
  volume.rescale_intercept = 100;
  std::vector<uint8_t> bytes(size_t(n.x) * n.y * n.z);
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i)
        bytes[size_t(i + n.x * (j + n.y * k))] = uint8_t(std::min(255.0, 3.0 * glm::length(glm::dvec3(i, j, k) - 7.5)));
  volume.voxels = VoxelBuffer(std::move(bytes));
  volume.source = "u8 ball";
  update_stored_range(volume);
  const surface_mesh mesh = extract(volume, 60.0);
  expect_closed(mesh, "rescaled u8 ball");
  // The normals point out of the inside (the ball, where data values are high).
  double outward = 0;
  for (size_t v = 0; v < mesh.positions.size(); ++v)
    outward += glm::dot(glm::dvec3(mesh.normals[v]), glm::dvec3(mesh.positions[v]) - 8.0);
  EXPECT_GT(outward, 0);
}

}  // namespace
}  // namespace lamina
