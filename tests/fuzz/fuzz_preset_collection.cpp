// libFuzzer target: parse_preset_collection on arbitrary text (ParaView's
// preset files: lists of colour maps, categorical and full transfer
// functions). Every preset is selected by its name, placed on a small
// volume rescaled and absolute, evaluated across and beyond its range, and
// survives its own file format.
#include <cmath>
#include <string_view>

#include "lamina/common/error.h"
#include "lamina/transfer/transfer_function.h"

namespace {

lamina::Volume small_volume() {
  lamina::Volume v;
  v.dims = {4, 1, 1};
  v.type = lamina::VoxelType::u8;
  v.voxels = {0, 1, 2, 5};
  v.source = "fuzz.raw";
  lamina::update_stored_range(v);
  return v;
}

// VTK's own HSV arithmetic lands a channel a few ulps past 1 (a hue exactly
// on a sextant edge: (5/6 - 2/3) / (1/6)); lamina keeps VTK's values.
bool unit(double v) { return v >= -1e-12 && v <= 1 + 1e-12; }

void check_one_line(const lamina::Error& e, std::string_view prefix) {
  const std::string_view m = e.what();
  if (e.kind != lamina::ErrorKind::bad_input || !m.starts_with(prefix) || m.find('\n') != std::string_view::npos)
    __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const lamina::Volume volume = small_volume();
  const std::string_view json(reinterpret_cast<const char*>(data), size);
  std::vector<lamina::TransferFunction> presets;
  try {
    presets = lamina::parse_preset_collection(json, "fuzz.json");
  } catch (const lamina::Error& e) {
    check_one_line(e, "fuzz.json: ");
    return 0;
  }
  for (const lamina::TransferFunction& preset : presets) {
    if (lamina::select_preset(presets, preset.name, "fuzz.json").name != preset.name) __builtin_trap();
    for (bool absolute : {false, true}) {
      lamina::PlacementParams params;
      params.absolute = absolute;
      lamina::TransferFunction tf;
      try {
        tf = lamina::place_on_volume(preset, volume, params);
      } catch (const lamina::Error& e) {
        // Only a categorical preset can refuse this volume (no colours).
        if (!preset.categorical) __builtin_trap();
        check_one_line(e, "");
        continue;
      }
      const lamina::ValueRange range = lamina::defined_range(tf);
      for (int i = -2; i <= 12; ++i) {
        const double x = range.min + (range.max - range.min) * i / 10.0;
        if (!std::isfinite(x)) continue;
        if (!unit(lamina::opacity_at(tf, x))) __builtin_trap();
        const glm::dvec3 c = lamina::color_at(tf, x);
        if (!unit(c.x) || !unit(c.y) || !unit(c.z)) __builtin_trap();
      }
      lamina::parse_transfer_function(lamina::to_json(tf), "fuzz.json");
    }
  }
  return 0;
}
