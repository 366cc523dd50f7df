// Writing OME-Zarr (NGFF 0.4: a Zarr v2 group of multiscale arrays, z y x),
// streaming: the input is read slab by slab of chunk thickness and each
// pyramid level is built from the one above as its planes arrive, so the
// memory held is a slab of the input and a chunk-thick slab per level,
// whatever the volume's size.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "lamina/common/progress.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/volume.h"

namespace lamina {

enum class ZarrCompressor { blosc_lz4, blosc_zstd, zstd, zlib, gzip, lz4, none };
// "blosc-lz4", "blosc-zstd", "zstd", "zlib", "gzip", "lz4", "none"; a usage error naming `flag` otherwise.
ZarrCompressor parse_zarr_compressor(const std::string& text, const std::string& flag);

struct ConvertParams {
  int chunk = 64;                                   // samples per chunk side
  ZarrCompressor compressor = ZarrCompressor::blosc_zstd;
  int clevel = 5;                                   // the compressor's level (1 to 9)
  // Pyramid levels, the full resolution included; 0: halve until the largest
  // side is at most 64 samples (or the volume is one voxel thick everywhere).
  int levels = 0;
  int64_t memory_mb = 0;                            // --memory: the slabs held must fit (0: no limit)
  ProgressFn progress;                              // hears "converting" by planes of the input done
};

// The samples [z, z + n) planes of the input, as a volume of their own whose
// voxels hold the planes x fastest (a view of a mapped file is fine).
using SlabReader = std::function<Volume(int z, int n)>;

struct ConvertStats {
  int levels = 0;
  int64_t chunks_written = 0;
  int64_t bytes_written = 0;     // compressed chunk bytes
  int64_t max_slab_bytes = 0;    // the largest input slab held
};

// Levels the default gives for `dims`.
int default_pyramid_levels(const glm::ivec3& dims);

// Writes `geometry`'s volume (read through `read_slab`) as OME-Zarr at `path`
// (a folder, created; an existing one is refused unless it is empty). The
// values written are the stored ones, or the data values as f32 where the
// file has a rescale. Throws a bad-input error naming `path` when it cannot
// write, and a usage error for a slab larger than the memory budget.
ConvertStats write_ome_zarr(const Volume& geometry, const SlabReader& read_slab, const std::string& path,
                            const ConvertParams& params = {});

// Converts the file `input` (any format read_volume reads; `raw` and
// `read` as it takes them) to OME-Zarr at `output`: a chunked input is read
// region by region, any other through read_volume, whose voxels are a view of
// the file or of the voxel cache for a large one, so that no whole copy is
// held; `read.memory_mb` is params.memory_mb when not given.
ConvertStats convert_to_ome_zarr(const std::string& input, const std::optional<RawParams>& raw, ReadParams read,
                                 const std::string& output, const ConvertParams& params = {});

}  // namespace lamina
