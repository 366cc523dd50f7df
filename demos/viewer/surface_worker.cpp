#include "surface_worker.h"

#include <chrono>
#include <exception>

#include "lamina/common/timing.h"
#include "lamina/surface/paged_isosurface.h"

namespace lamina {

SurfaceWorker::SurfaceWorker() : thread_([this] { run(); }) {}

SurfaceWorker::~SurfaceWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void SurfaceWorker::set_volume(std::shared_ptr<const Volume> volume) {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [this] { return !working_; });
  volume_ = std::move(volume);
  pending_.reset();
  done_.reset();
}

void SurfaceWorker::request(double isovalue) {
  {
    std::lock_guard lock(mutex_);
    pending_ = isovalue;
  }
  wake_.notify_all();
}

std::optional<ExtractedSurface> SurfaceWorker::take() {
  std::lock_guard lock(mutex_);
  return std::exchange(done_, std::nullopt);
}

bool SurfaceWorker::busy() const {
  std::lock_guard lock(mutex_);
  return working_ || pending_.has_value();
}

void SurfaceWorker::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || (pending_ && volume_); });
    if (stop_) return;
    ExtractedSurface result;
    result.isovalue = *std::exchange(pending_, std::nullopt);
    const std::shared_ptr<const Volume> volume = volume_;
    working_ = true;
    lock.unlock();
    // Extraction: the mesh with gradient normals, every core, from wherever
    // the samples are (a mapping, or the chunks of a large OME-Zarr or HDF5).
    const auto start = std::chrono::steady_clock::now();
    try {
      isosurface_params params;
      params.isovalues = {result.isovalue};
      result.mesh = std::make_shared<const surface_mesh>(extract_isosurface_paged(*volume, params));
    } catch (const std::exception& e) {
      result.error = e.what();
    }
    result.ms = milliseconds_since(start);
    lock.lock();
    working_ = false;
    done_ = std::move(result);
    idle_.notify_all();
  }
}

}  // namespace lamina
