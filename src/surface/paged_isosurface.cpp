#include "lamina/surface/paged_isosurface.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <sstream>
#include <string>

#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/surface/smoothing.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/volume/mapped_file.h"
#include "lamina/volume/reader_support.h"

namespace lamina {

namespace {

// The passes take slabs of 8 layers (surface/isosurface.cpp); a stage holds
// whole slabs and the layer on either side.
constexpr int64_t kStageRound = 8;
constexpr int64_t kStageMargin = 3;

uint64_t layer_bytes(const Volume& v) { return uint64_t(v.dims.x) * uint64_t(v.dims.y) * voxel_size(v.type); }

int64_t rounded_stage(int64_t layers) { return std::max<int64_t>(2, (layers + kStageRound - 1) / kStageRound) * kStageRound; }

// A mapped volume's stage: a quarter of its release window, so that the
// window's pages and a stage's stay within the window and a quarter.
int64_t mapped_stage_layers(const Volume& v, const isosurface_budget& budget) {
  return rounded_stage(int64_t(release_window_bytes(budget.memory_mb) / 4 / std::max<uint64_t>(1, layer_bytes(v))));
}

// A chunked volume's stage: one z layer of chunks, so that each chunk is
// decoded about once per pass (the next stage finds the chunks it shares in the cache).
int64_t chunked_stage_layers(const ChunkedVolume& chunked) { return rounded_stage(chunked.chunk_dims().z); }

std::string megabytes(uint64_t bytes) { return std::to_string((bytes + (1 << 20) - 1) >> 20) + " MB"; }

std::string millions(uint64_t n) {
  std::ostringstream s;
  s.precision(3);
  s << double(n) / 1e6 << "M";
  return s.str();
}

std::string isovalue_list(const std::vector<double>& isovalues) {
  std::ostringstream s;
  s.precision(10);
  for (size_t i = 0; i < isovalues.size(); ++i) s << (i ? "," : "") << isovalues[i];
  return s.str();
}

// Throws when the samples held, the extraction and the mesh of `vertices`
// and `triangles` (0 0: before counting) exceed the budget.
void check_budget(const Volume& volume, uint64_t samples, const isosurface_params& params,
                  const isosurface_budget& budget, uint64_t vertices, uint64_t triangles, bool counted) {
  if (budget.memory_mb <= 0) return;
  const uint64_t limit = uint64_t(budget.memory_mb) << 20;
  const uint64_t working = extraction_working_bytes(volume, params, vertices);
  const uint64_t mesh = mesh_bytes(vertices, triangles);
  // The checks and the smoothing run one after the other: the larger counts.
  const uint64_t checks = std::max(budget.topology_checks ? topology_check_bytes(vertices, triangles) : 0,
                                   budget.smoothing ? smoothing_bytes(vertices, triangles) : 0);
  const uint64_t total = samples + working + mesh + checks + kMeshReserveBytes;
  if (total <= limit) return;
  std::string problem;
  if (counted)
    problem = "the mesh at --iso " + isovalue_list(params.isovalues) + " (" + millions(vertices) + " vertices, " +
              millions(triangles) + " triangles) needs " + megabytes(total) + ", more than --memory " +
              std::to_string(budget.memory_mb) + " (mesh " + megabytes(mesh) +
              (checks ? ", checks and smoothing " + megabytes(checks) : "") + ", samples held " + megabytes(samples) +
              ", extraction " + megabytes(working) + ", program " + megabytes(kMeshReserveBytes) + ")";
  else
    problem = "extracting needs " + megabytes(total) + " before the mesh, more than --memory " +
              std::to_string(budget.memory_mb) + " (samples held " + megabytes(samples) + ", extraction " +
              megabytes(working) + ", program " + megabytes(kMeshReserveBytes) + ")";
  throw_bad_input(volume.source, problem);
}

// The extraction with the budget checked before counting and before the mesh is allocated.
surface_mesh extract_within(const Volume& volume, uint64_t samples, isosurface_params params,
                            const isosurface_budget& budget) {
  check_budget(volume, samples, params, budget, 0, 0, false);
  // The caller's own check (a renderer's budget) runs after this one.
  params.before_allocation = [&, caller = params.before_allocation](uint64_t vertices, uint64_t triangles) {
    check_budget(volume, samples, params, budget, vertices, triangles, true);
    if (caller) caller(vertices, triangles);
  };
  return extract_isosurface(volume, params);
}

// The addresses of a whole volume's samples, of which only a stage's layers
// are held: the rest is reserved address space (no memory), so the
// extraction indexes the samples as it would in memory.
class layer_window {
 public:
  layer_window(const Volume& geometry, layer_reader read)
      : read_(std::move(read)), layer_bytes_(layer_bytes(geometry)), size_(layer_bytes_ * uint64_t(geometry.dims.z)) {
    base_ = mmap(nullptr, std::max<uint64_t>(size_, 1), PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (base_ == MAP_FAILED) throw std::bad_alloc();
  }
  ~layer_window() { munmap(base_, std::max<uint64_t>(size_, 1)); }
  layer_window(const layer_window&) = delete;
  layer_window& operator=(const layer_window&) = delete;

  const uint8_t* data() const { return static_cast<const uint8_t*>(base_); }
  uint64_t size() const { return size_; }

  // Holds layers [first, end): drops those held outside, reads those missing.
  void hold(int64_t first, int64_t end) {
    if (end <= first_ || first >= end_) {
      drop(first_, end_);
      first_ = end_ = first;
    }
    if (first_ < first) drop(first_, first);
    if (end < end_) drop(end, end_);
    first_ = std::max(first_, first);
    end_ = std::min(end_, end);
    if (first < first_) read(first, first_);
    if (end_ < end) read(std::max(end_, first), end);
    first_ = first;
    end_ = end;
  }

 private:
  void read(int64_t first, int64_t end) { read_(first, end, static_cast<uint8_t*>(base_) + uint64_t(first) * layer_bytes_); }
  // Returns the whole pages of layers [first, end) to the kernel (they read as zeros until written again).
  void drop(int64_t first, int64_t end) {
    if (end <= first) return;
    const uint64_t page = uint64_t(sysconf(_SC_PAGESIZE));
    const uint64_t begin = (uint64_t(first) * layer_bytes_ + page - 1) / page * page;
    const uint64_t stop = uint64_t(end) * layer_bytes_ / page * page;
    if (stop > begin) madvise(static_cast<uint8_t*>(base_) + begin, stop - begin, MADV_DONTNEED);
  }

  layer_reader read_;
  uint64_t layer_bytes_ = 0;
  uint64_t size_ = 0;
  void* base_ = nullptr;
  int64_t first_ = 0, end_ = 0;  // the layers held
};


// extract_isosurface_by_layers with `held` bytes of samples held besides the window (a chunk cache).
surface_mesh extract_by_layers(const Volume& geometry, const layer_reader& read, int64_t stage_layers,
                               const isosurface_params& params, const isosurface_budget& budget, uint64_t held) {
  const int64_t stage = rounded_stage(stage_layers);
  const uint64_t samples = held + 2 * uint64_t(stage + kStageMargin) * layer_bytes(geometry);
  check_budget(geometry, samples, params, budget, 0, 0, false);
  auto window = std::make_shared<layer_window>(geometry, read);
  Volume volume = volume_geometry(geometry);
  volume.chunks.reset();
  volume.voxels = VoxelBuffer::view(window->data(), window->size(), window);
  isosurface_params staged = params;
  staged.stage_layers = stage;
  staged.prepare_layers = [&](int64_t first, int64_t end) { window->hold(first, end); };
  return extract_within(volume, samples, staged, budget);
}

}  // namespace

uint64_t mesh_bytes(uint64_t vertices, uint64_t triangles) {
  return vertices * 2 * sizeof(glm::vec3) + triangles * sizeof(std::array<uint32_t, 3>);
}

uint64_t topology_check_bytes(uint64_t vertices, uint64_t triangles) {
  // Three 16-byte directed edges a triangle, a 32-bit parent and a bit a vertex.
  return triangles * 3 * 16 + vertices * 4 + vertices / 8;
}

uint64_t extraction_working_bytes(const Volume& volume, const isosurface_params& params, uint64_t vertices) {
  const uint64_t rows = uint64_t(volume.dims.y) * uint64_t(volume.dims.z) + 1;
  // Per isovalue and sample row: five 32-bit counts and three 64-bit prefix sums.
  const uint64_t counts = params.isovalues.size() * rows * (5 * 4 + 3 * 8);
  // Per thread: two layers of side bytes (a padded row of pair bytes and a row record each row).
  const uint64_t sides = uint64_t(worker_count(params.threads)) * 2 * uint64_t(volume.dims.y) *
                         (uint64_t(volume.dims.x) + 16 + 32);
  // Face normals: a double 3-vector a vertex.
  const uint64_t faces = params.normals == surface_normals::faces ? vertices * 24 : 0;
  return counts + sides + faces;
}

uint64_t resident_sample_bytes(const Volume& volume, const isosurface_budget& budget) {
  const uint64_t layer = layer_bytes(volume);
  if (volume.chunks) {
    const int64_t stage = chunked_stage_layers(*volume.chunks);
    // The chunk cache, the window's stage and the decoded region copied into it.
    return volume.chunks->cache_capacity() + 2 * uint64_t(stage + kStageMargin) * layer;
  }
  if (volume.voxels.mapping())
    return std::min<uint64_t>(volume.voxels.size(), volume.voxels.mapping()->release_window() +
                                                        uint64_t(mapped_stage_layers(volume, budget)) * layer);
  return volume.voxels.size();
}

layered_volume open_pvti_layers(const std::string& path, const ReadParams& params) {
  auto layout = std::make_shared<const PvtiLayout>(read_pvti_layout(detail::read_file_bytes(path), path, params));
  layered_volume layered;
  const glm::ivec3 n = layout->dims;
  layered.geometry = volume_geometry(read_pvti_region(*layout, glm::ivec3(0), {n.x, n.y, 1}, params));
  layered.geometry.dims = n;
  int thinnest = n.z;
  for (const PvtiPiece& piece : layout->pieces) thinnest = std::min(thinnest, piece.dims.z);
  layered.stage_layers = std::max(1, thinnest);
  const uint64_t layer = layer_bytes(layered.geometry);
  layered.read = [layout, params, n, layer](int64_t first, int64_t end, uint8_t* out) {
    const Volume part = read_pvti_region(*layout, {0, 0, int(first)}, {n.x, n.y, int(end - first)}, params);
    std::memcpy(out, part.voxels.data(), uint64_t(end - first) * layer);
  };
  return layered;
}

void find_stored_range(layered_volume& layered) {
  const glm::ivec3 n = layered.geometry.dims;
  const uint64_t layer = layer_bytes(layered.geometry);
  ValueRange range{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (int64_t first = 0; first < n.z; first += layered.stage_layers) {
    const int64_t end = std::min<int64_t>(first + layered.stage_layers, n.z);
    Volume part = volume_geometry(layered.geometry);
    part.dims.z = int(end - first);
    std::vector<uint8_t> bytes(uint64_t(end - first) * layer);
    layered.read(first, end, bytes.data());
    part.voxels = VoxelBuffer(std::move(bytes));
    update_stored_range(part);
    range.min = std::min(range.min, part.stored_range.min);
    range.max = std::max(range.max, part.stored_range.max);
  }
  layered.geometry.stored_range = range;
}

surface_mesh extract_isosurface_by_layers(const Volume& geometry, const layer_reader& read, int64_t stage_layers,
                                          const isosurface_params& params, const isosurface_budget& budget) {
  return extract_by_layers(geometry, read, stage_layers, params, budget, 0);
}

surface_mesh extract_isosurface_paged(const Volume& volume, const isosurface_params& params,
                                      const isosurface_budget& budget) {
  const uint64_t samples = resident_sample_bytes(volume, budget);
  if (volume.chunks) {
    ChunkedVolume& chunked = *volume.chunks;
    const glm::ivec3 n = volume.dims;
    const uint64_t layer = layer_bytes(volume);
    const layer_reader read = [&](int64_t first, int64_t end, uint8_t* out) {
      const Volume part = chunked.read_region({0, 0, int(first)}, {n.x, n.y, int(end - first)});
      std::memcpy(out, part.voxels.data(), uint64_t(end - first) * layer);
    };
    return extract_by_layers(volume, read, chunked_stage_layers(chunked), params, budget, chunked.cache_capacity());
  }
  if (volume.voxels.mapping()) {
    // The pages the passes read are released as they go (the mapping's window).
    isosurface_params staged = params;
    const uint64_t stage_bytes = uint64_t(mapped_stage_layers(volume, budget)) * layer_bytes(volume);
    staged.stage_layers = mapped_stage_layers(volume, budget);
    staged.prepare_layers = [&](int64_t, int64_t) { note_voxels_read(volume.voxels, stage_bytes); };
    return extract_within(volume, samples, staged, budget);
  }
  return extract_within(volume, samples, params, budget);
}

}  // namespace lamina
