#include "volume_loader.h"

#include "lamina/cli/commands.h"
#include "lamina/paging/budget.h"
#include "lamina/paging/coarse_level.h"
#include "lamina/paging/page_fill.h"
#include "lamina/volume/chunked_volume.h"

namespace lamina {

LoadedVolume load_volume(const LoadRequest& request, const ProgressFn& progress) {
  LoadedVolume loaded;
  ReadParams read = request.read;
  read.progress = progress;
  // A chunked file beyond the texture budget or --memory stays in its chunks: pages are filled from them.
  read.chunked_reading = ReadParams::ChunkedReading::when_large;
  read.chunked_page_bytes =
      uint64_t(texture_budget_bytes({.physical_bytes = physical_memory_bytes(), .host_memory_mb = read.memory_mb}));
  // A chunked file left in its chunks is opened without a pass: the one pass
  // that finds the brick ranges gives its exact stored range.
  const bool chunked_file = !request.raw && is_chunked_path(request.path);
  if (chunked_file) read.find_stored_range = false;
  loaded.volume = cli::load_volume_argument(request.path, request.raw, read);
  Volume& v = loaded.volume;
  const BrickGrid grid = make_brick_grid(v.dims, v.spacing, request.brick_size);
  finish_stored_range(v, grid, progress);
  loaded.ranges = volume_brick_ranges(grid, v, progress);
  loaded.coarse_factor = request.coarse_factor == 0 ? coarse_level_factor(v.dims) : request.coarse_factor;
  if (loaded.coarse_factor > 1) {
    CoarseLevelParams params;
    params.factor = loaded.coarse_factor;
    params.progress = progress;
    // The file's own lower level where its pyramid has one, else built from the full resolution.
    loaded.coarse = coarse_level_from_file(v, request.raw ? std::string() : request.path, read, params,
                                           &loaded.coarse_file_level);
    const Volume& c = *loaded.coarse;
    loaded.coarse_ranges = volume_brick_ranges(make_brick_grid(c.dims, c.spacing, request.brick_size), c);
  }
  // The histogram the editor shows: of a volume left in its chunks, its
  // coarse level's (over the full resolution's range) rather than another
  // full pass.
  if (progress) progress("histogram", 0);
  const bool from_coarse = v.chunks && v.voxels.empty() && loaded.coarse;
  loaded.histogram = make_histogram(from_coarse ? *loaded.coarse : v);
  if (progress) progress("histogram", 1);
  return loaded;
}

VolumeLoader::~VolumeLoader() {
  cancel_ = true;
  if (thread_.joinable()) thread_.join();
}

void VolumeLoader::start(LoadRequest request) {
  if (thread_.joinable()) thread_.join();
  path_ = request.path;
  started_ = std::chrono::steady_clock::now();
  {
    std::lock_guard lock(mutex_);
    status_ = {"reading", 0, 0};
    finished_ = false;
    result_.reset();
    error_ = nullptr;
  }
  cancel_ = false;
  thread_ = std::thread([this, request = std::move(request)] {
    std::optional<LoadedVolume> result;
    std::exception_ptr error;
    try {
      result = load_volume(request, [this](std::string_view phase, double fraction) { report(phase, fraction); });
    } catch (const Cancelled&) {
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard lock(mutex_);
    result_ = std::move(result);
    error_ = error;
    finished_ = true;
  });
}

void VolumeLoader::report(std::string_view phase, double fraction) {
  if (cancel_) throw Cancelled{};
  std::lock_guard lock(mutex_);
  status_.phase = phase;
  status_.fraction = fraction;
}

LoadStatus VolumeLoader::status() const {
  std::lock_guard lock(mutex_);
  LoadStatus s = status_;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  return s;
}

std::optional<LoadedVolume> VolumeLoader::take() {
  {
    std::lock_guard lock(mutex_);
    if (!finished_) return std::nullopt;
  }
  thread_.join();
  std::optional<LoadedVolume> result = std::move(result_);
  result_.reset();
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  return result;
}

}  // namespace lamina
