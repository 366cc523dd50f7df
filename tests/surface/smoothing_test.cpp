// Taubin smoothing (surface/smoothing.h): a binary ball's staircase comes
// closer to the analytic sphere and its volume stays; a smooth sphere stays
// where it is; the topology does not change.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <numbers>
#include <utility>

#include "lamina/surface/mesh_topology.h"
#include "lamina/surface/smoothing.h"

namespace lamina {
namespace {

constexpr double kRadius = 12.3;
const glm::dvec3 kCentre(20.2, 19.7, 20.4);

// A ball of radius kRadius sampled on a 40^3 grid: binary (0 or 255: a
// segmentation's staircase) or the signed distance (f32).
Volume ball(bool binary) {
  Volume v;
  v.dims = {40, 40, 40};
  v.type = binary ? VoxelType::u8 : VoxelType::f32;
  v.source = binary ? "binary ball" : "distance ball";
  v.voxels.resize(size_t(v.voxel_count()) * voxel_size(v.type));
  for (int k = 0; k < 40; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i) {
        const double d = kRadius - glm::length(glm::dvec3(i + 0.5, j + 0.5, k + 0.5) - kCentre);
        const size_t at = v.index(i, j, k);
        if (binary) {
          v.voxels[at] = d >= 0 ? 255 : 0;
        } else {
          const float f = float(d);
          std::memcpy(v.voxels.data() + at * 4, &f, 4);
        }
      }
  update_stored_range(v);
  return v;
}

double rms_distance(const surface_mesh& mesh) {
  double sum = 0;
  for (const glm::vec3& p : mesh.positions) {
    const double e = glm::length(glm::dvec3(p) - kCentre) - kRadius;
    sum += e * e;
  }
  return std::sqrt(sum / double(mesh.positions.size()));
}

const double kBallVolume = 4.0 / 3.0 * std::numbers::pi * kRadius * kRadius * kRadius;

void expect_same_topology(const surface_mesh& a, const surface_mesh& b) {
  const mesh_topology ta = measure_topology(a.positions, a.triangles), tb = measure_topology(b.positions, b.triangles);
  EXPECT_EQ(ta.components, tb.components);
  EXPECT_EQ(ta.euler_characteristic(), tb.euler_characteristic());
  EXPECT_EQ(tb.boundary_edges, 0);
  EXPECT_EQ(tb.nonmanifold_edges, 0);
  EXPECT_EQ(tb.misoriented_edges, 0);
  EXPECT_EQ(tb.degenerate_triangles, 0);
}

// The ball's exact mesh (binary at 127.5, distance at 0) and the same smoothed.
std::pair<surface_mesh, surface_mesh> exact_and_smoothed(bool binary, int iterations) {
  isosurface_params params;
  params.isovalues = {binary ? 127.5 : 0.0};
  std::pair<surface_mesh, surface_mesh> meshes;
  meshes.first = extract_isosurface(ball(binary), params);
  meshes.second = meshes.first;
  smooth_mesh(meshes.second, {.iterations = iterations});
  return meshes;
}

TEST(Smoothing, ABinaryBallComesCloserToTheSphereAndKeepsItsVolume) {
  const auto [exact, smoothed] = exact_and_smoothed(true, 20);
  const double before = rms_distance(exact), after = rms_distance(smoothed);
  const double volume_before = enclosed_volume(exact), volume_after = enclosed_volume(smoothed);
  std::cout << "binary ball: rms distance " << before << " -> " << after << " voxels, volume error "
            << volume_before / kBallVolume - 1 << " -> " << volume_after / kBallVolume - 1 << "\n";
  EXPECT_LT(after, 0.6 * before);
  EXPECT_LT(std::abs(volume_after / kBallVolume - 1), 0.02);
  EXPECT_LE(std::abs(volume_after - kBallVolume), std::abs(volume_before - kBallVolume) + 0.005 * kBallVolume);
  EXPECT_EQ(smoothed.triangles, exact.triangles);
  expect_same_topology(exact, smoothed);
  // Normals: unit, and pointing outward (radially) within 25 degrees.
  for (size_t v = 0; v < smoothed.positions.size(); ++v) {
    const glm::dvec3 n(smoothed.normals[v]), radial = glm::normalize(glm::dvec3(smoothed.positions[v]) - kCentre);
    ASSERT_NEAR(glm::length(n), 1.0, 1e-5);
    ASSERT_GT(glm::dot(n, radial), std::cos(25 * std::numbers::pi / 180)) << v;
  }
}

TEST(Smoothing, ASmoothSphereStaysOnTheSphere) {
  const auto [exact, smoothed] = exact_and_smoothed(false, 10);
  const double before = rms_distance(exact), after = rms_distance(smoothed);
  std::cout << "distance ball: rms distance " << before << " -> " << after << " voxels, volume error "
            << enclosed_volume(exact) / kBallVolume - 1 << " -> " << enclosed_volume(smoothed) / kBallVolume - 1
            << "\n";
  EXPECT_LT(after, before + 0.01);
  EXPECT_LT(std::abs(enclosed_volume(smoothed) / kBallVolume - 1), 0.005);
  expect_same_topology(exact, smoothed);
}

TEST(Smoothing, ZeroIterationsLeaveTheMesh) {
  const auto [exact, same] = exact_and_smoothed(false, 0);
  EXPECT_EQ(same.positions, exact.positions);
  EXPECT_EQ(same.normals, exact.normals);
}

}  // namespace
}  // namespace lamina
