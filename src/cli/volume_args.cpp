#include <cmath>

#include "lamina/cli/commands.h"
#include "lamina/common/error.h"
#include "lamina/volume/phantoms.h"

namespace lamina::cli {

void add_raw_flags(FlagParser& parser, RawFlags& raw) {
  parser.option("raw-dims", &raw.dims, "raw volume: samples X,Y,Z (makes the file raw)");
  parser.option("raw-type", &raw.type, "raw volume: u8, i8, u16, i16, u32, i32 or f32");
  parser.option("raw-spacing", &raw.spacing, "raw volume: spacing X,Y,Z (default 1,1,1)");
  parser.option("raw-endian", &raw.endian, "raw volume: little (default) or big");
  parser.option("series", &raw.series, "DICOM folder: the series to read (N from 'lamina info DIR', or its UID)");
}

std::optional<RawParams> raw_params(const FlagParser& parser, const RawFlags& raw) {
  const bool any = parser.given("raw-dims") || parser.given("raw-type") || parser.given("raw-spacing") ||
                   parser.given("raw-endian");
  if (!any) return std::nullopt;
  if (!parser.given("raw-dims")) throw_usage("--raw-dims", "required for a raw volume");
  if (!parser.given("raw-type")) throw_usage("--raw-type", "required for a raw volume");
  if (raw.endian != "little" && raw.endian != "big") throw_usage("--raw-endian", "expected little or big");
  RawParams params;
  params.dims = raw.dims;
  params.type = parse_voxel_type(raw.type, "--raw-type");
  params.spacing = raw.spacing;
  params.big_endian = raw.endian == "big";
  return params;
}

void add_array_flags(FlagParser& parser, ArrayFlags& flags) {
  parser.option("array", &flags.array, "VTK file: the data array to read (default: the active scalars)");
  parser.option("component", &flags.component,
                "VTK file: component N of a multi-component array, or magnitude (default)");
}

ReadParams read_params(const ArrayFlags& flags, const RawFlags& raw) {
  ReadParams params;
  params.array = flags.array;
  params.dicom_series = raw.series;
  if (!flags.component.empty() && flags.component != "magnitude") {
    const int n = parse_int("--component", flags.component);
    if (n < 0) throw_usage("--component", "expected a component number >= 0 or magnitude");
    params.component = n;
  }
  return params;
}

Volume load_volume_argument(const std::string& path, const std::optional<RawParams>& raw, const ReadParams& params) {
  const bool chosen = !params.array.empty() || params.component != kMagnitude;
  if (path.empty() || path.rfind("phantom:", 0) == 0) {
    if (chosen) throw_usage("--array", "a phantom has one array");
    return make_phantom(path.empty() ? "marschner-lobb" : path.substr(8));
  }
  return read_volume(path, raw, params);
}

}  // namespace lamina::cli
