// Headerless raw voxels, described by RawParams.
#include "lamina/common/error.h"
#include "lamina/volume/reader_support.h"
#include "lamina/volume/readers.h"

namespace lamina {

using namespace detail;

namespace {

Volume read_raw_bytes(std::string_view bytes, const std::string& source, const RawParams& raw, const ReadParams& params,
                      const MappedInput* input) {
  check_geometry(source, glm::i64vec3(raw.dims), raw.spacing, raw.type, geometry_cap(params, input));
  Volume volume;
  volume.source = source;
  volume.dims = raw.dims;
  volume.spacing = raw.spacing;
  set_first_sample(volume, glm::dvec3(0.0));
  const uint64_t need = uint64_t(volume.voxel_count()) * voxel_size(raw.type);
  const std::string dims = std::to_string(raw.dims.x) + "x" + std::to_string(raw.dims.y) + "x" + std::to_string(raw.dims.z);
  // A size mismatch almost always means wrong dims or type, so both ways are errors.
  if (bytes.size() != need)
    throw_bad_input(source, "raw " + dims + " " + std::string(to_string(raw.type)) + " needs " + std::to_string(need) +
                                " bytes, file holds " + std::to_string(bytes.size()) +
                                (bytes.size() < need ? " (too short)" : " (too long)"));
  store_file_voxels(volume, bytes, FileType{raw.type}, raw.big_endian, 1, -1, params, input,
                    "raw " + dims + " " + std::string(to_string(raw.type)) + (raw.big_endian ? " big" : " little"));
  return volume;
}

}  // namespace

Volume read_raw_memory(std::string_view bytes, const std::string& source, const RawParams& raw,
                       const ReadParams& params) {
  return read_raw_bytes(bytes, source, raw, params, nullptr);
}

Volume read_raw(const std::string& path, const RawParams& raw, const ReadParams& params) {
  const MappedInput input = map_input(path, params);
  return read_raw_bytes(input.bytes(), path, raw, params, &input);
}

}  // namespace lamina
