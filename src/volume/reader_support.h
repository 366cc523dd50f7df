// What the volume readers share: file bytes, the read progress, number
// parsing, where the voxels go (mapped, cached or in memory) and the
// placement of the box from a file's sample grid; with the codecs
// (volume/codecs.h) and the voxel conversion (volume/voxel_conversion.h).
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
#include "lamina/volume/codecs.h"
#include "lamina/volume/mapped_file.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/volume.h"
#include "lamina/volume/voxel_conversion.h"

namespace lamina::detail {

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

// The progress of the ReadProgressScope on this thread (empty: none).
const ProgressFn& current_read_progress();

// The whole file; throws when it is missing, not a regular file or unreadable.
std::string read_file_bytes(const std::string& path);
// `length` bytes at `offset` of a regular file, or fewer where the file ends.
std::string read_file_range(const std::string& path, uint64_t offset, uint64_t length);

// Whitespace-separated numbers; exactly `expected` of them unless it is 0.
// `what` names them in messages.
std::vector<double> parse_numbers(std::string_view text, size_t expected, const std::string& source, const char* what);
// `count` whitespace-separated numbers written as `type`, native byte order;
// throws when a value does not fit the type.
std::string encode_ascii(std::string_view text, size_t count, FileType type, const std::string& source,
                         const char* what = "ascii DataArray");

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
