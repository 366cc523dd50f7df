// Zarr v2 arrays and OME-Zarr (NGFF 0.4) multiscale groups, read chunk by
// chunk (volume/chunked_volume.h). The metadata parser and the chunk decoder
// are here, apart from the files, for the fuzz targets and the tests.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "lamina/volume/reader_support.h"

namespace lamina::detail {

// A .zarray, checked: what reading its chunks needs.
struct ZarrArray {
  std::vector<int64_t> shape;   // the array's dimensions, slowest first (as Zarr lists them)
  std::vector<int64_t> chunks;  // the chunk shape, as long as `shape`
  FileType type;                // the dtype as lamina reads it (f8: f64, stored as f32)
  bool big_endian = false;
  bool fortran_order = false;   // "order": "F": the first dimension fastest within a chunk
  double fill_value = 0;        // for chunks absent from the store (null: 0)
  std::string compressor;       // "" (none), "blosc", "zlib", "gzip", "zstd", "lz4", "bz2", "lzma"
  char separator = '.';         // dimension_separator: chunk keys "0.0.0" or "0/0/0"
  uint64_t chunk_bytes() const;  // bytes of one decoded chunk
};

// Parses .zarray text; throws a bad-input error naming `source` on anything
// malformed or unsupported (zarr_format other than 2, a structured or 64-bit
// integer dtype, a filter, an unknown compressor).
ZarrArray parse_zarray(std::string_view text, const std::string& source);

// The bytes of one chunk as stored in the file, decompressed: exactly
// array.chunk_bytes() of them, or a bad-input error naming `source` and `what`
// (the chunk's key) for corrupt data or a chunk of the wrong size.
std::vector<uint8_t> decode_zarr_chunk(std::string_view stored, const ZarrArray& array, const std::string& source,
                                       const std::string& what);

// One scale level of an OME-Zarr multiscale group (.zattrs "multiscales").
struct OmeAxis {
  std::string name;  // "t", "c", "z", "y", "x" or another
  std::string type;  // "time", "channel", "space" or ""
  std::string unit;  // "micrometer", ... or ""
};
struct OmeLevel {
  std::string path;               // the array's folder, relative to the group
  std::vector<double> scale;      // per axis, the level's and the multiscale's transforms combined
  std::vector<double> translation;
};
// A channel's value window (.zattrs "omero" "channels" [i] "window"): its
// "min" and "max" (the values the writer says the data holds), else its
// "start" and "end" (the display window); `known` false when it has neither
// as finite numbers with lo <= hi. Display metadata: never an error.
struct OmeWindow {
  bool known = false;
  double lo = 0, hi = 0;
  std::string from;  // "min/max" or "start/end"
};
struct OmeMultiscale {
  std::vector<OmeAxis> axes;
  std::vector<OmeLevel> levels;   // full resolution first
  std::string version;
  std::vector<OmeWindow> windows; // one per omero channel, in order (empty without omero)
};
// Parses the first multiscale of .zattrs text; throws naming `source` when
// there is none or it is malformed. `ndim` is the arrays' dimension count
// when axes are not named (versions before 0.3: t, c, z, y, x from the end).
OmeMultiscale parse_ome_multiscale(std::string_view text, const std::string& source);

}  // namespace lamina::detail
