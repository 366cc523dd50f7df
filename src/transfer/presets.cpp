// Built-in presets and what --tf accepts.
//
// How each preset meets a volume's values:
// - "grayscale", "mri" and the normalised form of "default" are authored on
//   t in [0, 1] across data_range(volume): x = min + t (max - min).
// - "ct-skin-bone" and "ct-bone" are authored in 12-bit CT numbers
//   (Hounsfield + 1024: air 0, soft tissue ~1050, bone from ~1150 up; the
//   convention of VTK's headsq head, whose examples put skin at 500 and bone
//   at 1150). Integer data wider than 8 bits whose range spans at least 1000
//   is taken as CT: as stored when its minimum is >= -100, as signed
//   Hounsfield units (x = n - 1024) when it goes below -100. Anything else
//   (8-bit or float data) gets the CT-number axis [0, 4095] stretched over its
//   data range, so the landmarks keep their place relative to a 12-bit scan.
// - "default" is "ct-skin-bone" for CT data as above, else a cool-to-warm
//   normalised ramp.
// - "iso" is normalised too: a narrow opacity tent at mid-range.
#include <algorithm>
#include <filesystem>

#include "common/error.h"
#include "transfer/auto_classify.h"
#include "transfer/transfer_function.h"
#include "volume/histogram.h"

namespace lamina {

namespace {

// A preset point on its authoring axis: x, colour, opacity (linear segments).
struct PresetPoint {
  double x = 0;
  glm::dvec3 rgb{0.0};
  double alpha = 0;
};

// Colour and opacity share their x positions in every built-in preset.
TransferFunction from_points(const std::string& name, ColorSpace space, const std::vector<PresetPoint>& points,
                             double scale, double offset) {
  TransferFunction tf;
  tf.name = name;
  tf.color_space = space;
  for (const PresetPoint& p : points) {
    const double x = offset + scale * p.x;
    tf.colors.push_back({x, p.rgb});
    tf.opacities.push_back({x, p.alpha});
  }
  return tf;
}

bool is_ct(const Volume& volume) {
  const bool wide_integer = volume.type == VoxelType::i16 || volume.type == VoxelType::u16 ||
                            volume.type == VoxelType::i32 || volume.type == VoxelType::u32;
  return wide_integer && data_range(volume).width() >= 1000;
}

// scale and offset taking a CT number n to this volume's data value.
std::pair<double, double> ct_axis(const Volume& volume) {
  const ValueRange range = data_range(volume);
  if (is_ct(volume)) return {1.0, range.min < -100 ? -1024.0 : 0.0};
  // A constant volume still needs increasing x: give it a unit-wide axis.
  return {(range.width() > 0 ? range.width() : 1.0) / 4095.0, range.min};
}

// Skin: a translucent tent on the air/tissue boundary (CT numbers 350..800,
// the partial-volume voxels of the surface), nothing inside soft tissue
// (~1050, which fills the head and would fog it), then bone rising from its
// iso value 1150 to nearly opaque ivory.
const std::vector<PresetPoint> kCtSkinBone = {
    {0, {0.0, 0.0, 0.0}, 0.0},
    {350, {0.55, 0.25, 0.15}, 0.0},
    {550, {0.93, 0.65, 0.52}, 0.18},
    {800, {0.93, 0.65, 0.52}, 0.05},
    {1000, {0.90, 0.60, 0.50}, 0.0},
    {1120, {0.90, 0.80, 0.70}, 0.0},
    {1250, {0.98, 0.94, 0.86}, 0.55},
    {1500, {1.0, 0.98, 0.92}, 0.90},
    {4095, {1.0, 1.0, 1.0}, 0.95},
};

const std::vector<PresetPoint> kCtBone = {
    {0, {0.0, 0.0, 0.0}, 0.0},
    {1120, {0.75, 0.62, 0.50}, 0.0},
    {1250, {0.95, 0.88, 0.78}, 0.60},
    {1500, {1.0, 0.98, 0.92}, 0.92},
    {4095, {1.0, 1.0, 1.0}, 0.95},
};

// Grey values, opacity proportional to the value.
const std::vector<PresetPoint> kGrayscale = {
    {0.0, {0.0, 0.0, 0.0}, 0.0},
    {1.0, {1.0, 1.0, 1.0}, 1.0},
};

// T1 MRI: the background (lowest ~6%) transparent, tissue faint and warm,
// the bright fat of the scalp and marrow more opaque.
const std::vector<PresetPoint> kMri = {
    {0.0, {0.0, 0.0, 0.0}, 0.0},
    {0.06, {0.20, 0.12, 0.10}, 0.0},
    {0.20, {0.55, 0.40, 0.35}, 0.02},
    {0.40, {0.85, 0.70, 0.60}, 0.06},
    {0.65, {0.98, 0.90, 0.80}, 0.30},
    {1.0, {1.0, 1.0, 1.0}, 0.60},
};

// Moreland's cool-to-warm over the range, transparent at the bottom 5%.
const std::vector<PresetPoint> kCoolWarm = {
    {0.0, {0.230, 0.299, 0.754}, 0.0},
    {0.05, {0.230, 0.299, 0.754}, 0.0},
    {0.5, {0.865, 0.865, 0.865}, 0.25},
    {1.0, {0.706, 0.016, 0.150}, 0.8},
};

// An iso-surface look: a narrow opacity tent around the middle of the range
// (the Marschner-Lobb phantom's iso value 0.5), blue below, warm above.
const std::vector<PresetPoint> kIso = {
    {0.0, {0.20, 0.40, 0.90}, 0.0},
    {0.40, {0.45, 0.60, 0.90}, 0.0},
    {0.50, {0.95, 0.85, 0.60}, 0.6},
    {0.60, {0.95, 0.55, 0.35}, 0.0},
    {1.0, {0.90, 0.30, 0.20}, 0.0},
};

}  // namespace

std::vector<std::string> preset_names() {
  return {"default", "grayscale", "ct-skin-bone", "ct-bone", "mri", "iso"};
}

std::optional<TransferFunction> make_preset(std::string_view name, const Volume& volume) {
  const ValueRange range = data_range(volume);
  // A constant volume still needs increasing x: give it a unit-wide axis.
  const double width = range.width() > 0 ? range.width() : 1.0;
  const auto [ct_scale, ct_offset] = ct_axis(volume);
  if (name == "default") {
    if (is_ct(volume)) return from_points("default", ColorSpace::rgb, kCtSkinBone, ct_scale, ct_offset);
    return from_points("default", ColorSpace::diverging, kCoolWarm, width, range.min);
  }
  if (name == "grayscale") return from_points("grayscale", ColorSpace::rgb, kGrayscale, width, range.min);
  if (name == "mri") return from_points("mri", ColorSpace::rgb, kMri, width, range.min);
  if (name == "iso") return from_points("iso", ColorSpace::rgb, kIso, width, range.min);
  if (name == "ct-skin-bone") return from_points("ct-skin-bone", ColorSpace::rgb, kCtSkinBone, ct_scale, ct_offset);
  if (name == "ct-bone") return from_points("ct-bone", ColorSpace::rgb, kCtBone, ct_scale, ct_offset);
  return std::nullopt;
}

TransferFunction resolve_transfer_function(const std::string& spec, const Volume& volume) {
  if (spec.empty()) return *make_preset("default", volume);
  if (spec == "auto") {
    TransferFunction tf = classify_automatically(make_histogram(volume)).transfer_function;
    tf.name = "auto";
    return tf;
  }
  if (std::optional<TransferFunction> preset = make_preset(spec, volume)) return *preset;
  std::error_code error;
  if (std::filesystem::exists(spec, error)) return load_transfer_function(spec);
  std::string names;
  for (const std::string& n : preset_names()) names += (names.empty() ? "" : ", ") + n;
  throw_bad_input(spec, "not a transfer-function file, \"auto\" or a preset (" + names + ")");
}

}  // namespace lamina
