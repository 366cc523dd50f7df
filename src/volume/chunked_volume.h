// Chunked volumes: files whose voxels are stored in chunks compressed one by
// one (OME-Zarr, chunked HDF5), read a box at a time.
//
// A ChunkedVolume knows the volume's geometry and its chunk grid from the
// file's metadata alone; read_region decodes only the chunks the box
// overlaps, through a cache of decoded chunks bounded in bytes (a share of
// --memory), and counts what it did (ChunkStats) so that tests, `lamina
// info --json` and lamina-mpi --json can show that a page fill, a rank's
// part or a slab of the brick-range pass read only its chunks.
//
// Chunks cover the volume on a regular grid from sample 0: chunk (a, b, c)
// holds samples [(a, b, c) * chunk_dims, + chunk_dims) clipped to the volume.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <glm/vec3.hpp>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "lamina/geometry/bricks.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/volume.h"

namespace lamina {

// What reading a chunked volume has cost so far.
struct ChunkStats {
  int64_t chunks_decoded = 0;  // chunks decoded (a cache hit is not counted)
  int64_t chunks_missing = 0;  // of those, absent from the file: the fill value
  int64_t bytes_read = 0;      // compressed bytes read from the file
  int64_t cache_hits = 0;      // chunks found decoded in the cache
  // The most bytes of decoded chunks alive at once: those the cache holds
  // and those the reads in flight hold (what bounds a paged render's memory
  // besides the regions the readers asked for).
  int64_t peak_decoded_bytes = 0;
};

// One format's chunks: the readers (zarr.cpp, hdf5.cpp) implement it.
class ChunkSource {
 public:
  virtual ~ChunkSource() = default;
  // The samples of chunk `index` (in the chunk grid), clipped to the volume,
  // as lamina stores them (Volume::type, native byte order, x fastest);
  // adds the bytes it read from the file to `bytes_read` and sets `missing`
  // when the file has no such chunk (the fill value). Called from several
  // threads at once.
  virtual std::vector<uint8_t> decode_chunk(const glm::ivec3& index, int64_t& bytes_read, bool& missing) = 0;
};

// The decoded chunks kept, least recently used dropped first once they hold
// more than `capacity` bytes (0: none kept).
class ChunkCache {
 public:
  explicit ChunkCache(uint64_t capacity) : capacity_(capacity) {}
  std::shared_ptr<const std::vector<uint8_t>> find(int64_t key);
  void insert(int64_t key, std::shared_ptr<const std::vector<uint8_t>> chunk);
  uint64_t held_bytes() const;
  uint64_t capacity() const { return capacity_; }

 private:
  using Entry = std::pair<int64_t, std::shared_ptr<const std::vector<uint8_t>>>;
  uint64_t capacity_ = 0;
  uint64_t held_ = 0;
  std::list<Entry> order_;  // most recently used first
  std::unordered_map<int64_t, std::list<Entry>::iterator> index_;
  mutable std::mutex mutex_;
};

// The cache's share of a host memory budget (ReadParams::memory_mb, 0: none
// given): an eighth of it (the textures take up to half on llvmpipe, a pass's
// block of chunks half the cache), else 256 MiB.
uint64_t chunk_cache_bytes(int64_t memory_mb);

class ChunkedVolume {
 public:
  // `geometry`: everything of the volume but its voxels (its stored_range
  // unknown, 0 0); `chunk_dims`: samples per chunk along x, y, z.
  ChunkedVolume(Volume geometry, const glm::ivec3& chunk_dims, std::unique_ptr<ChunkSource> source,
                uint64_t cache_bytes);

  const Volume& geometry() const { return geometry_; }
  const glm::ivec3& chunk_dims() const { return chunk_dims_; }
  // Chunks along x, y, z.
  glm::ivec3 chunk_counts() const;
  int64_t chunk_count() const;
  uint64_t cache_capacity() const { return cache_.capacity(); }

  // Samples [first, first + dims) as a volume of their own (the whole's type,
  // rescale and axes, its box where they sit; stored_range computed),
  // decoding only the chunks they overlap. Throws a bad-input error naming
  // the file when the box is not inside the volume or a chunk is corrupt.
  Volume read_region(const glm::ivec3& first, const glm::ivec3& dims);

  ChunkStats stats() const;

  // A stored range the file's metadata states (OME-Zarr's omero window),
  // unchecked against the samples, and where it comes from; nullopt: none.
  void set_metadata_range(const ValueRange& range, std::string from);
  std::optional<ValueRange> metadata_range() const { return metadata_range_; }
  const std::string& metadata_range_from() const { return metadata_range_from_; }

  // What one full pass over the chunks found (paging/page_fill.h,
  // scan_chunked_volume): the exact stored range and the brick ranges of one
  // grid, kept so that whoever needs either later does not pass again.
  struct FullPass {
    ValueRange stored_range;
    BrickGrid grid;
    std::vector<BrickRange> ranges;
  };
  void remember_full_pass(std::shared_ptr<const FullPass> pass);
  std::shared_ptr<const FullPass> full_pass() const;

 private:
  std::shared_ptr<const std::vector<uint8_t>> chunk(const glm::ivec3& index);

  Volume geometry_;
  glm::ivec3 chunk_dims_{1};
  // Bytes of decoded chunks alive now and at most: shared with each chunk's
  // deleter, which may run after this volume is gone.
  struct LiveBytes {
    std::atomic<int64_t> now{0}, peak{0};
  };
  std::unique_ptr<ChunkSource> source_;
  std::shared_ptr<LiveBytes> live_ = std::make_shared<LiveBytes>();
  ChunkCache cache_;
  std::atomic<int64_t> decoded_{0}, missing_{0}, bytes_{0}, hits_{0};
  std::optional<ValueRange> metadata_range_;
  std::string metadata_range_from_;
  std::shared_ptr<const FullPass> full_pass_;
  mutable std::mutex full_pass_mutex_;
};

// Whether `path` names a chunked volume: a Zarr array or OME-Zarr group (a
// folder holding .zarray, .zattrs or .zgroup, or a name ending in .zarr) or
// an HDF5 dataset (FILE.h5, .hdf5, .he5, .hdf, optionally :/path/to/dataset).
bool is_chunked_path(const std::string& path);

// Opens `path` (is_chunked_path) from its metadata alone; ReadParams::level,
// channel and time choose the array and the 3D part of it.
std::unique_ptr<ChunkedVolume> open_chunked_volume(const std::string& path, const ReadParams& params = {});
std::unique_ptr<ChunkedVolume> open_zarr(const std::string& path, const ReadParams& params = {});
std::unique_ptr<ChunkedVolume> open_hdf5(const std::string& path, const ReadParams& params = {});

// The levels of the file's multiscale pyramid: an OME-Zarr group's datasets
// (full resolution first); 1 for a bare Zarr array or HDF5.
int pyramid_levels(const std::string& path);
// The finest lower level of `path`'s pyramid (ReadParams::level 0 being the
// volume read) whose samples are at most `dims` along every axis; 0 when
// there is none (the file has no lower level, or none that small).
int pyramid_level_within(const std::string& path, const ReadParams& params, const glm::ivec3& dims);
// The coarsest level of `path`'s pyramid whose smallest spacing is at most
// `spacing` (world units: a far view's pixel footprint), 0 when only the full resolution is.
int pyramid_level_for_spacing(const std::string& path, const ReadParams& params, double spacing);

// The whole volume read from its chunks into memory (check_in_core), slab by
// slab of chunk thickness, so that only a slab of chunks is held at a time.
Volume read_chunked_whole(ChunkedVolume& chunked, const ReadParams& params = {});

// The volume left in its chunks (Volume::chunks set, no voxels): its
// geometry and its stored range. With ReadParams::find_stored_range the range
// is exact, found in one pass of for_each_chunk_block (which holds no more
// than a block of chunks at a time whatever the volume's size). Without it
// no chunk of the full resolution is decoded and the range is a first
// estimate (Volume::stored_range_estimated): the file's metadata range
// (ChunkedVolume::metadata_range), else the range of the pyramid's coarsest
// level when it takes at most a chunk cache, else unknown (0 0); the caller
// replaces it by the exact one its own full pass finds (paging/page_fill.h,
// finish_stored_range), the pass that finds the brick ranges.
Volume read_chunked_in_place(std::shared_ptr<ChunkedVolume> chunked, const ReadParams& params = {});

// Whether read_volume leaves a chunked volume of `bytes` decoded bytes in its
// chunks under `params` (ReadParams::chunked_reading).
bool reads_in_place(uint64_t bytes, const ReadParams& params);

// The bytes of a block of chunks for a pass with a chunk cache of
// `cache_bytes`: half of it (at least one chunk is read whatever this says).
uint64_t chunk_block_bytes(uint64_t cache_bytes);

// Visits the whole volume in blocks of whole chunks, each holding at most
// `max_bytes` decoded samples (one chunk at least): a z-layer of chunks at a
// time, cut along y and then x until a block fits. `visit` gets each block's
// samples and its first sample in the whole; blocks do not overlap.
void for_each_chunk_block(ChunkedVolume& chunked, uint64_t max_bytes,
                          const std::function<void(const Volume& block, const glm::ivec3& first)>& visit,
                          const ProgressFn& progress = {});

}  // namespace lamina
