// The decoded-voxel cache: files whose voxels need decoding (gzip NRRD and
// NIfTI, compressed VTI, byte-swapped or f64 data) and are large are decoded
// once, streaming, into a file of lamina's stored voxels (native byte order,
// x fastest: the layout of Volume::voxels, not bricked; the page fills read
// it through the mapping as they read an uncompressed file), and every open
// after that maps it.
//
// An entry lives in the cache folder under a name derived from the file's
// path and how it was read (array, component); its header holds a magic, the
// key (path, size, mtime in ns, a hash of the file's first MiB, the reader's
// choices), the voxel type, count and byte size, the stored range and a
// checksum of itself. An entry whose header does not match in every field, or
// whose length is not header + voxels, is rebuilt, never trusted. It is
// written under a temporary name and renamed into place, so a reader never
// sees half an entry; a failed decode leaves nothing behind.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "lamina/volume/reader_support.h"
#include "lamina/volume/readers.h"

namespace lamina::detail {

// The cache folder for `params` (see ReadParams::cache_dir); "" when none can be found.
std::string cache_folder(const ReadParams& params);

// Whether voxels of `decoded_bytes` that need decoding go through the cache.
bool wants_cache(uint64_t decoded_bytes, const ReadParams& params);

// Gives the file-order bytes of the voxels to `sink` in pieces, in order, all
// of them or throws (a short or corrupt stream is a one-line error).
using ByteSink = std::function<void(std::string_view)>;
using ByteSource = std::function<void(const ByteSink&)>;

// Sets volume.voxels (a view of the mapped entry), volume.type and
// volume.stored_range from the cache entry for `path` read as `reader`,
// building it from `source` first when it is missing, stale or corrupt.
// Returns false, having done nothing, when no cache folder can be used
// (the caller decodes in memory instead).
bool read_through_cache(Volume& volume, const std::string& path, const std::string& reader, FileType type,
                        bool big_endian, int components, int component, const ReadParams& params,
                        const ByteSource& source);

// The path of the entry read_through_cache uses (for tests and messages).
std::string cache_entry_path(const std::string& path, const std::string& reader, const ReadParams& params);

}  // namespace lamina::detail
