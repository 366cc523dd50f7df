// The viewer's isosurface worker (demos/viewer/surface_worker.h, GL-free):
// of the isovalues asked for while it works, the latest wins and its mesh is
// the one extract_isosurface gives; a new volume drops the old one's work; a
// failed extraction says why.
#include "surface_worker.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "lamina/volume/phantoms.h"

namespace lamina {
namespace {

std::shared_ptr<const Volume> blob(int n) {
  return std::make_shared<const Volume>(make_gaussian_blob({.dims = {n, n, n}}));
}

// Waits until the worker has nothing left to do (at most 60 s).
void wait_idle(const SurfaceWorker& worker) {
  const auto start = std::chrono::steady_clock::now();
  while (worker.busy() && std::chrono::steady_clock::now() - start < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_FALSE(worker.busy());
}

TEST(SurfaceWorker, TheLatestIsovalueAskedForWins) {
  const auto volume = blob(64);
  SurfaceWorker worker;
  worker.set_volume(volume);
  for (int i = 1; i <= 40; ++i) worker.request(0.01 * i);
  wait_idle(worker);
  const std::optional<ExtractedSurface> done = worker.take();
  ASSERT_TRUE(done);
  ASSERT_TRUE(done->mesh) << done->error;
  EXPECT_EQ(done->isovalue, 0.01 * 40);
  isosurface_params params;
  params.isovalues = {0.01 * 40};
  const surface_mesh expected = extract_isosurface(*volume, params);
  EXPECT_EQ(done->mesh->positions, expected.positions);
  EXPECT_EQ(done->mesh->triangles, expected.triangles);
  EXPECT_GT(done->mesh->triangles.size(), 100u);
  EXPECT_FALSE(worker.take()) << "a surface is taken once";
}

TEST(SurfaceWorker, ANewVolumeDropsTheOldOnesWork) {
  SurfaceWorker worker;
  worker.set_volume(blob(48));
  worker.request(0.3);
  worker.set_volume(blob(24));
  EXPECT_FALSE(worker.take());
  EXPECT_FALSE(worker.busy());
  worker.request(0.3);
  wait_idle(worker);
  const std::optional<ExtractedSurface> done = worker.take();
  ASSERT_TRUE(done && done->mesh);
  for (const glm::vec3& p : done->mesh->positions) ASSERT_LE(p.x, 24.0f) << "extracted from the new volume";
}

TEST(SurfaceWorker, AFailedExtractionSaysWhy) {
  SurfaceWorker worker;
  worker.set_volume(blob(16));
  worker.request(std::nan(""));
  wait_idle(worker);
  const std::optional<ExtractedSurface> done = worker.take();
  ASSERT_TRUE(done);
  EXPECT_FALSE(done->mesh);
  EXPECT_FALSE(done->error.empty());
}

}  // namespace
}  // namespace lamina
