// Loading a volume off the GL thread (GL-free): reading the file, its
// histogram, slice3d's brick ranges and the coarse level
// (paging/coarse_level.h), each reporting its progress, so the viewer stays
// responsive and shows what is happening. The GL upload follows on the GL
// thread, a step a frame (Slice3dRenderer::upload_step).
#pragma once

#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "lamina/common/progress.h"
#include "lamina/geometry/bricks.h"
#include "lamina/volume/histogram.h"
#include "lamina/volume/readers.h"

namespace lamina {

struct LoadRequest {
  std::string path;                 // a file, a DICOM folder, "phantom:NAME", "" (the default phantom)
  std::optional<RawParams> raw;
  ReadParams read;
  int coarse_factor = 0;            // 0: by size (coarse_level_factor), 1: no coarse level, else the factor
  int brick_size = 8;               // slice3d's skipping bricks (Slice3dOptions::brick_size)
};

struct LoadedVolume {
  Volume volume;
  Histogram histogram;
  std::vector<BrickRange> ranges;   // for make_brick_grid(volume.dims, volume.spacing, brick_size)
  std::optional<Volume> coarse;     // the coarse level, where the volume gets one
  std::vector<BrickRange> coarse_ranges;
  int coarse_factor = 1;
  int coarse_file_level = 0;        // the pyramid level the coarse level is (0: built from the full resolution)
};

// The steps, on the calling thread: read, histogram, brick ranges, coarse
// level (and its ranges). Throws what the reader throws.
LoadedVolume load_volume(const LoadRequest& request, const ProgressFn& progress = {});

// What the loading thread last reported.
struct LoadStatus {
  std::string phase;
  double fraction = 0;
  double seconds = 0;               // since the load began
};

// One load at a time on a thread of its own.
class VolumeLoader {
 public:
  VolumeLoader() = default;
  ~VolumeLoader();                  // cancels a running load (at its next progress report) and waits
  VolumeLoader(const VolumeLoader&) = delete;
  VolumeLoader& operator=(const VolumeLoader&) = delete;

  void start(LoadRequest request);
  bool busy() const { return thread_.joinable(); }
  const std::string& path() const { return path_; }
  LoadStatus status() const;
  // The finished load (the loader is then idle again), nullopt while it
  // runs; rethrows the load's error.
  std::optional<LoadedVolume> take();

 private:
  struct Cancelled {};
  void report(std::string_view phase, double fraction);

  std::thread thread_;
  std::string path_;
  std::chrono::steady_clock::time_point started_;
  mutable std::mutex mutex_;
  LoadStatus status_;
  bool finished_ = false;
  std::optional<LoadedVolume> result_;
  std::exception_ptr error_;
  std::atomic<bool> cancel_{false};
};

}  // namespace lamina
