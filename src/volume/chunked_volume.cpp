#include "lamina/volume/chunked_volume.h"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/volume/reader_support.h"

namespace lamina {

namespace fs = std::filesystem;

std::shared_ptr<const std::vector<uint8_t>> ChunkCache::find(int64_t key) {
  const std::lock_guard lock(mutex_);
  const auto it = index_.find(key);
  if (it == index_.end()) return nullptr;
  order_.splice(order_.begin(), order_, it->second);
  return it->second->second;
}

void ChunkCache::insert(int64_t key, std::shared_ptr<const std::vector<uint8_t>> chunk) {
  const std::lock_guard lock(mutex_);
  if (capacity_ == 0 || chunk->size() > capacity_ || index_.count(key)) return;
  held_ += chunk->size();
  order_.emplace_front(key, std::move(chunk));
  index_[key] = order_.begin();
  while (held_ > capacity_) {
    held_ -= order_.back().second->size();
    index_.erase(order_.back().first);
    order_.pop_back();
  }
}

uint64_t ChunkCache::held_bytes() const {
  const std::lock_guard lock(mutex_);
  return held_;
}

uint64_t chunk_cache_bytes(int64_t memory_mb) {
  return memory_mb > 0 ? (uint64_t(memory_mb) << 20) / 8 : uint64_t(256) << 20;
}

ChunkedVolume::ChunkedVolume(Volume geometry, const glm::ivec3& chunk_dims, std::unique_ptr<ChunkSource> source,
                             uint64_t cache_bytes)
    : geometry_(std::move(geometry)), chunk_dims_(chunk_dims), source_(std::move(source)), cache_(cache_bytes) {
  if (glm::any(glm::lessThan(chunk_dims_, glm::ivec3(1))))
    throw_bad_input(geometry_.source, "chunk dimensions must be at least 1");
}

glm::ivec3 ChunkedVolume::chunk_counts() const { return (geometry_.dims + chunk_dims_ - 1) / chunk_dims_; }

int64_t ChunkedVolume::chunk_count() const {
  const glm::ivec3 n = chunk_counts();
  return int64_t(n.x) * n.y * n.z;
}

ChunkStats ChunkedVolume::stats() const {
  return {decoded_.load(), missing_.load(), bytes_.load(), hits_.load(), live_->peak.load()};
}

std::shared_ptr<const std::vector<uint8_t>> ChunkedVolume::chunk(const glm::ivec3& index) {
  const glm::ivec3 n = chunk_counts();
  const int64_t key = index.x + int64_t(n.x) * (index.y + int64_t(n.y) * index.z);
  if (auto hit = cache_.find(key)) {
    ++hits_;
    return hit;
  }
  int64_t bytes = 0;
  bool missing = false;
  // The chunk's bytes count as alive from here until its last holder (the
  // cache, a read in flight) lets it go.
  auto* samples = new std::vector<uint8_t>(source_->decode_chunk(index, bytes, missing));
  const int64_t size_bytes = int64_t(samples->size());
  const int64_t now = live_->now += size_bytes;
  for (int64_t peak = live_->peak.load(); now > peak && !live_->peak.compare_exchange_weak(peak, now);) {
  }
  const std::shared_ptr<const std::vector<uint8_t>> decoded(samples, [live = live_, size_bytes](const std::vector<uint8_t>* p) {
    live->now -= size_bytes;
    delete p;
  });
  const glm::ivec3 lo = index * chunk_dims_, size = glm::min(lo + chunk_dims_, geometry_.dims) - lo;
  if (decoded->size() != size_t(size.x) * size_t(size.y) * size_t(size.z) * voxel_size(geometry_.type))
    throw_bad_input(geometry_.source, "chunk decoder gave the wrong number of bytes");
  ++decoded_;
  missing_ += missing;
  bytes_ += bytes;
  cache_.insert(key, decoded);
  return decoded;
}

Volume ChunkedVolume::read_region(const glm::ivec3& first, const glm::ivec3& dims) {
  const glm::ivec3 end = first + dims;
  if (glm::any(glm::lessThan(first, glm::ivec3(0))) || glm::any(glm::lessThan(dims, glm::ivec3(1))) ||
      glm::any(glm::greaterThan(end, geometry_.dims)))
    throw_bad_input(geometry_.source, "the region asked for is not inside the volume's samples");
  Volume part = volume_geometry(geometry_);
  part.dims = dims;
  part.origin = geometry_.origin + geometry_.direction * (glm::dvec3(first) * geometry_.spacing);
  const size_t size = voxel_size(geometry_.type);
  std::vector<uint8_t> bytes(size_t(part.voxel_count()) * size);

  // Step 1: the chunks the region overlaps, [lo, hi] in the chunk grid.
  const glm::ivec3 lo = first / chunk_dims_, hi = (end - 1) / chunk_dims_;
  std::vector<glm::ivec3> chunks;
  for (int c = lo.z; c <= hi.z; ++c)
    for (int b = lo.y; b <= hi.y; ++b)
      for (int a = lo.x; a <= hi.x; ++a) chunks.push_back({a, b, c});

  // Step 2: each decoded (in parallel: decoding is the cost) and its overlap
  // with the region copied row by row; the chunks' overlaps are disjoint.
  parallel_for(0, int64_t(chunks.size()), [&](int64_t n) {
    const glm::ivec3 index = chunks[size_t(n)];
    const auto data = chunk(index);
    const glm::ivec3 c0 = index * chunk_dims_, csize = glm::min(c0 + chunk_dims_, geometry_.dims) - c0;
    const glm::ivec3 o0 = glm::max(c0, first), o1 = glm::min(c0 + csize, end);
    const size_t row = size_t(o1.x - o0.x) * size;
    for (int k = o0.z; k < o1.z; ++k)
      for (int j = o0.y; j < o1.y; ++j) {
        const size_t from = (size_t(k - c0.z) * size_t(csize.y) + size_t(j - c0.y)) * size_t(csize.x) + size_t(o0.x - c0.x);
        const size_t to = part.index(o0.x - first.x, j - first.y, k - first.z);
        std::memcpy(bytes.data() + to * size, data->data() + from * size, row);
      }
  });
  part.voxels = VoxelBuffer(std::move(bytes));
  update_stored_range(part);
  return part;
}

void ChunkedVolume::set_metadata_range(const ValueRange& range, std::string from) {
  metadata_range_ = range;
  metadata_range_from_ = std::move(from);
}

void ChunkedVolume::remember_full_pass(std::shared_ptr<const FullPass> pass) {
  const std::lock_guard lock(full_pass_mutex_);
  full_pass_ = std::move(pass);
}

std::shared_ptr<const ChunkedVolume::FullPass> ChunkedVolume::full_pass() const {
  const std::lock_guard lock(full_pass_mutex_);
  return full_pass_;
}

bool is_chunked_path(const std::string& path) {
  const std::string name = detail::lower(path);
  if (name.ends_with(".zarr") || name.ends_with(".zarr/")) return true;
  std::error_code ec;
  if (fs::is_directory(path, ec))
    return fs::exists(fs::path(path) / ".zarray", ec) || fs::exists(fs::path(path) / ".zattrs", ec) ||
           fs::exists(fs::path(path) / ".zgroup", ec);
  for (const char* ext : {".h5", ".hdf5", ".he5", ".hdf"})
    if (name.ends_with(ext) || name.find(std::string(ext) + ":") != std::string::npos) return true;
  return false;
}

std::unique_ptr<ChunkedVolume> open_chunked_volume(const std::string& path, const ReadParams& params) {
  const std::string name = detail::lower(path);
  std::error_code ec;
  if (name.ends_with(".zarr") || name.ends_with(".zarr/") || fs::is_directory(path, ec)) return open_zarr(path, params);
  return open_hdf5(path, params);
}

int pyramid_level_within(const std::string& path, const ReadParams& params, const glm::ivec3& dims) {
  const int levels = pyramid_levels(path);
  for (int level = 1; level < levels; ++level) {
    ReadParams at = params;
    at.level = level;
    if (glm::all(glm::lessThanEqual(open_chunked_volume(path, at)->geometry().dims, dims))) return level;
  }
  return 0;
}

int pyramid_level_for_spacing(const std::string& path, const ReadParams& params, double spacing) {
  int chosen = 0;
  for (int level = 1, levels = pyramid_levels(path); level < levels; ++level) {
    ReadParams at = params;
    at.level = level;
    const glm::dvec3 s = open_chunked_volume(path, at)->geometry().spacing;
    if (std::min({s.x, s.y, s.z}) > spacing) break;
    chosen = level;
  }
  return chosen;
}

bool reads_in_place(uint64_t bytes, const ReadParams& params) {
  switch (params.chunked_reading) {
    case ReadParams::ChunkedReading::whole: return false;
    case ReadParams::ChunkedReading::in_place: return true;
    case ReadParams::ChunkedReading::when_large:
      return bytes > detail::in_core_cap(params) || (params.chunked_page_bytes > 0 && bytes > params.chunked_page_bytes);
  }
  return false;
}

uint64_t chunk_block_bytes(uint64_t cache_bytes) { return std::max<uint64_t>(cache_bytes / 2, 1); }

void for_each_chunk_block(ChunkedVolume& chunked, uint64_t max_bytes,
                          const std::function<void(const Volume& block, const glm::ivec3& first)>& visit,
                          const ProgressFn& progress) {
  const Volume& g = chunked.geometry();
  const glm::ivec3 c = chunked.chunk_dims(), n = chunked.chunk_counts();
  // Step 1: the block's size in chunks: a whole z-layer of them, halved along
  // y, then along x, until its samples take at most max_bytes.
  const uint64_t chunk_bytes = uint64_t(c.x) * uint64_t(c.y) * uint64_t(c.z) * voxel_size(g.type);
  glm::ivec3 block(n.x, n.y, 1);
  while (block.y > 1 && uint64_t(block.x) * uint64_t(block.y) * chunk_bytes > max_bytes) block.y = (block.y + 1) / 2;
  while (block.x > 1 && uint64_t(block.x) * uint64_t(block.y) * chunk_bytes > max_bytes) block.x = (block.x + 1) / 2;
  // Step 2: the blocks in z, y, x order, clipped to the volume.
  ProgressCounter counter(progress, "reading", int64_t(n.z));
  counter.start();
  for (int k = 0; k < n.z; ++k) {
    for (int j = 0; j < n.y; j += block.y)
      for (int i = 0; i < n.x; i += block.x) {
        const glm::ivec3 first = glm::ivec3(i, j, k) * c;
        const glm::ivec3 end = glm::min(glm::ivec3(i + block.x, j + block.y, k + 1) * c, g.dims);
        visit(chunked.read_region(first, end - first), first);
      }
    counter.add(1);
  }
}

namespace {

// A first stored range without decoding the full resolution (read_chunked_in_place):
// the metadata's, else the coarsest pyramid level's when it takes at most a chunk cache.
bool estimate_stored_range(const ChunkedVolume& chunked, const ReadParams& params, Volume& volume) {
  if (const auto range = chunked.metadata_range()) {
    volume.stored_range = *range;
    volume.notes.push_back("stored range from " + chunked.metadata_range_from() + " (an estimate until a full pass)");
    return true;
  }
  const std::string& path = chunked.geometry().source;
  const int levels = pyramid_levels(path);
  if (params.level >= levels - 1) return false;
  ReadParams coarsest = params;
  coarsest.level = levels - 1;
  coarsest.progress = {};
  const auto level = open_chunked_volume(path, coarsest);
  const Volume& g = level->geometry();
  if (uint64_t(g.voxel_count()) * voxel_size(g.type) > chunked.cache_capacity()) return false;
  volume.stored_range = read_chunked_whole(*level, coarsest).stored_range;
  volume.notes.push_back("stored range from level " + std::to_string(levels - 1) +
                         " of the pyramid (an estimate until a full pass)");
  return true;
}

}  // namespace

Volume read_chunked_in_place(std::shared_ptr<ChunkedVolume> chunked, const ReadParams& params) {
  Volume volume = volume_geometry(chunked->geometry());
  if (params.find_stored_range) {
    ValueRange range{INFINITY, -INFINITY};
    for_each_chunk_block(*chunked, chunk_block_bytes(chunked->cache_capacity()), [&](const Volume& block, const glm::ivec3&) {
      range = {std::min(range.min, block.stored_range.min), std::max(range.max, block.stored_range.max)};
    }, params.progress);
    volume.stored_range = range;
  } else {
    volume.stored_range_estimated = true;
    if (!estimate_stored_range(*chunked, params, volume)) {
      volume.stored_range = {0, 0};
      volume.notes.push_back("stored range unknown until a full pass");
    }
  }
  volume.chunks = std::move(chunked);
  volume.notes.push_back("read from its chunks as the renderer samples it (" +
                         std::to_string(volume.chunks->chunk_count()) + " chunks, a cache of " +
                         std::to_string(volume.chunks->cache_capacity() >> 20) + " MiB)");
  return volume;
}

Volume read_chunked_whole(ChunkedVolume& chunked, const ReadParams& params) {
  const Volume& g = chunked.geometry();
  detail::check_in_core(g.source, uint64_t(g.voxel_count()) * voxel_size(g.type), params);
  Volume volume = volume_geometry(g);
  const size_t size = voxel_size(g.type), slice = size_t(g.dims.x) * size_t(g.dims.y) * size;
  std::vector<uint8_t> bytes(size_t(g.voxel_count()) * size);
  ValueRange range{INFINITY, -INFINITY};
  // Slab by slab of chunk thickness: each chunk is decoded once and dropped.
  const int thickness = chunked.chunk_dims().z;
  ProgressCounter counter(params.progress, "reading", g.dims.z);
  counter.start();
  for (int z = 0; z < g.dims.z; z += thickness) {
    const int n = std::min(thickness, g.dims.z - z);
    const Volume slab = chunked.read_region({0, 0, z}, {g.dims.x, g.dims.y, n});
    std::memcpy(bytes.data() + size_t(z) * slice, slab.voxels.data(), size_t(n) * slice);
    range = {std::min(range.min, slab.stored_range.min), std::max(range.max, slab.stored_range.max)};
    counter.add(n);
  }
  volume.voxels = VoxelBuffer(std::move(bytes));
  volume.stored_range = range;
  const ChunkStats s = chunked.stats();
  volume.notes.push_back(std::to_string(s.chunks_decoded) + " chunks decoded (" + std::to_string(s.chunks_missing) +
                         " missing: the fill value), " + std::to_string(s.bytes_read) + " bytes read");
  return volume;
}

}  // namespace lamina
