// Headerless raw voxels, described by RawParams.
#include "common/error.h"
#include "volume/reader_support.h"
#include "volume/readers.h"

namespace lamina {

using namespace detail;

Volume read_raw_memory(std::string_view bytes, const std::string& source, const RawParams& raw,
                       const ReadParams& params) {
  check_geometry(source, glm::i64vec3(raw.dims), raw.spacing, raw.type, params.max_bytes);
  Volume volume;
  volume.source = source;
  volume.dims = raw.dims;
  volume.spacing = raw.spacing;
  set_first_sample(volume, glm::dvec3(0.0));
  const uint64_t need = uint64_t(volume.voxel_count()) * voxel_size(raw.type);
  // A size mismatch almost always means wrong dims or type, so both ways are errors.
  if (bytes.size() != need)
    throw_bad_input(source, "raw " + std::to_string(raw.dims.x) + "x" + std::to_string(raw.dims.y) + "x" +
                                std::to_string(raw.dims.z) + " " + std::string(to_string(raw.type)) + " needs " +
                                std::to_string(need) + " bytes, file holds " + std::to_string(bytes.size()) +
                                (bytes.size() < need ? " (too short)" : " (too long)"));
  store_voxels(volume, bytes, FileType{raw.type}, raw.big_endian);
  return volume;
}

Volume read_raw(const std::string& path, const RawParams& params) {
  return read_raw_memory(read_file_bytes(path), path, params);
}

}  // namespace lamina
