// What the volume readers share: file bytes, inflate, base64, byte order,
// number parsing and the placement of the box from a file's sample grid.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <glm/mat3x3.hpp>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lamina/common/progress.h"
#include "lamina/common/quote.h"
#include "lamina/volume/mapped_file.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/volume.h"

namespace lamina::detail {

// A scalar type as a file stores it: one of lamina's voxel types, or f64,
// which lamina stores as f32 (with a note).
struct FileType {
  VoxelType type = VoxelType::u8;
  bool f64 = false;
  size_t size() const { return f64 ? 8 : voxel_size(type); }
};

// ReadParams::progress for the readers: while a scope lives, file reads on
// its thread report "reading" by bytes read, and inflate "decompressing" by
// bytes produced.
class ReadProgressScope {
 public:
  explicit ReadProgressScope(const ProgressFn& progress);
  ~ReadProgressScope();
  ReadProgressScope(const ReadProgressScope&) = delete;
  ReadProgressScope& operator=(const ReadProgressScope&) = delete;

 private:
  const ProgressFn* previous_;
};

// The whole file; throws when it is missing, not a regular file or unreadable.
std::string read_file_bytes(const std::string& path);
// `length` bytes at `offset` of a regular file, or fewer where the file ends.
std::string read_file_range(const std::string& path, uint64_t offset, uint64_t length);

// The first `wanted` bytes of a zlib or gzip stream (auto-detected;
// concatenated gzip members continue the stream). Returns fewer when the
// stream ends early, so the caller can report what the header promised.
// Throws on corrupt data, naming `what` ("gzip data", "zlib block 3").
std::string inflate_prefix(std::string_view compressed, uint64_t wanted, const std::string& source,
                           const std::string& what);

// Inflates `compressed` (zlib or gzip, as inflate_prefix) in pieces of a few
// MiB, drops the first `skip` bytes and gives the next `wanted` to `sink`;
// returns how many it gave (fewer when the stream ends early: the caller
// reports what the header promised). Compressed bytes read from `map`
// are counted against its release window.
uint64_t inflate_stream(std::string_view compressed, uint64_t skip, uint64_t wanted, const std::string& source,
                        const std::string& what, const std::function<void(std::string_view)>& sink,
                        const MappedRegion* map = nullptr);

// The same for an xz stream (what vtkLZMADataCompressor writes) and a bzip2
// stream (NRRD's bzip2 encoding; concatenated streams continue).
std::string unxz_prefix(std::string_view compressed, uint64_t wanted, const std::string& source,
                        const std::string& what);
std::string bunzip2_prefix(std::string_view compressed, uint64_t wanted, const std::string& source,
                           const std::string& what);
// One LZ4 block (vtkLZ4DataCompressor: raw blocks, no frame) that must
// decompress to exactly `size` bytes.
std::string lz4_block(std::string_view compressed, uint64_t size, const std::string& source, const std::string& what);

// Base64 with whitespace skipped; '=' padding may close any 4-character
// group, since VTK encodes an array's header and its data separately.
std::string decode_base64(std::string_view text, const std::string& source);

// Whitespace-separated numbers; exactly `expected` of them unless it is 0.
// `what` names them in messages.
std::vector<double> parse_numbers(std::string_view text, size_t expected, const std::string& source, const char* what);
// `count` whitespace-separated numbers written as `type`, native byte order;
// throws when a value does not fit the type.
std::string encode_ascii(std::string_view text, size_t count, FileType type, const std::string& source,
                         const char* what = "ascii DataArray");

// Sets volume.type from `file_type`, allocates voxel_count() samples and
// fills them from `bytes` (file order, `big_endian` or not) in native order,
// converting f64 to f32; then computes the stored range (NaN policy).
// `bytes` must hold at least voxel_count() * file_type.size() bytes.
void store_voxels(Volume& volume, std::string_view bytes, FileType file_type, bool big_endian);

// store_voxels for tuples of `components` values (x fastest): sample n is
// component `component` of tuple n, or for component < 0 the tuple's
// magnitude (Euclidean norm, as ParaView colours a vector array), stored as
// f32. One component is store_voxels itself.
void store_tuples(Volume& volume, std::string_view bytes, FileType file_type, bool big_endian, int components,
                  int component);

// A path reader's file, mapped whole (read-only): the *_memory readers get
// none and store every voxel in memory.
struct MappedInput {
  std::string path;
  std::shared_ptr<const MappedRegion> map;  // null for an empty file
  bool find_stored_range = true;            // ReadParams::find_stored_range
  std::string_view bytes() const {
    return map ? std::string_view(reinterpret_cast<const char*>(map->data()), size_t(map->size())) : std::string_view();
  }
};
// The whole file, or `length` bytes at `offset` (a shorter file is an error naming it).
MappedInput map_input(const std::string& path, const ReadParams& params);
MappedInput map_input_range(const std::string& path, uint64_t offset, uint64_t length, const ReadParams& params);

// The byte cap check_geometry applies: none for a path reader (its voxels are
// mapped, cached or checked by check_in_core when decoded in memory), else
// in_core_cap.
uint64_t geometry_cap(const ReadParams& params, const MappedInput* input);
// What a reader may allocate for voxels decoded in memory: max_bytes, or the
// memory budget when smaller.
uint64_t in_core_cap(const ReadParams& params);
// Throws a bad-input error when `bytes` of voxels decoded in memory exceed in_core_cap.
void check_in_core(const std::string& source, uint64_t bytes, const ReadParams& params);

// Makes volume.voxels a view of `data` when `input` maps it and its bytes are
// lamina's voxels as they are (one component, native byte order, not f64),
// then finds the stored range over the mapping. Returns false otherwise.
bool view_voxels(Volume& volume, std::string_view data, FileType type, bool big_endian, int components,
                 const MappedInput* input);

// Stores the voxels of `data` (file order, as store_tuples takes them): a view
// of the mapping where view_voxels can, else through the cache where `input`
// is given and wants_cache says so (`reader` names how the file was read, for
// the cache key), else in memory (check_in_core, then store_tuples).
void store_file_voxels(Volume& volume, std::string_view data, FileType type, bool big_endian, int components,
                       int component, const ReadParams& params, const MappedInput* input, const std::string& reader);

// store_tuples one piece at a time: file-order bytes in (any split, a tuple
// may straddle two pieces), lamina's stored voxels out, with the stored range
// and the same checks and values as store_tuples.
class VoxelConverter {
 public:
  VoxelConverter(std::string source, FileType type, bool big_endian, int components, int component);
  VoxelType stored_type() const { return stored_; }
  using VoxelSink = std::function<void(const uint8_t* voxels, size_t bytes)>;
  void push(std::string_view bytes, const VoxelSink& out);
  uint64_t voxels() const { return count_; }
  ValueRange range() const { return {lo_, hi_}; }

 private:
  void convert(const uint8_t* tuple, uint8_t* out);
  void update_range(const uint8_t* voxels, size_t n);  // and counts them
  std::string source_;
  FileType type_;
  bool swap_ = false;
  int components_ = 1, component_ = -1;
  VoxelType stored_ = VoxelType::u8;
  std::string carry_;
  std::vector<uint8_t> batch_;
  uint64_t count_ = 0;
  double lo_ = INFINITY, hi_ = -INFINITY;
};

// Spacing = the lengths of the columns of `axes` (the file's step along i, j,
// k in world space), direction = the columns normalised; a direction that is
// not orthonormal (shear) is orthonormalised by Gram-Schmidt, with a note.
void set_axes(Volume& volume, const glm::dmat3& axes);
// The box corner half a voxel before the file's sample (0, 0, 0).
void set_first_sample(Volume& volume, const glm::dvec3& first_sample);

// Text helpers: trimmed view, strict number parsing, lower case. Quote file text in messages with lamina::quote (common/quote.h).
std::string_view trim(std::string_view text);
std::optional<double> parse_double(std::string_view text);
std::optional<int64_t> parse_int(std::string_view text);
std::string lower(std::string_view text);

}  // namespace lamina::detail
