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
//
// Preset files (ParaView's and lamina's) meet the volume in place_on_volume.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "lamina/common/error.h"
#include "lamina/transfer/auto_classify.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/histogram.h"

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

std::vector<OpacityPoint> default_opacity(double lo, double hi) {
  return {{lo, 0.0, 0.5, 0.0}, {hi, 1.0, 0.5, 0.0}};
}

namespace {

// The widest span of label values a categorical table holds, one entry per value.
constexpr double kMaxLabelSpan = 16383;

// A unit-wide axis for a constant volume, so points keep increasing x.
ValueRange placement_range(const Volume& volume) {
  const ValueRange range = data_range(volume);
  return range.width() > 0 ? range : ValueRange{range.min, range.min + 1.0};
}

// ParaView's ApplyPreset with rescaling (vtkSMTransferFunctionProxy): the
// points sorted by x with std::sort, normalised to [0, 1] by their first and
// last x (unless they already span it), then scaled onto the range. The
// unstable sort matters: it reorders points of equal x (four of "Muted
// Blue-Green"'s sit at 0.5), and that order is the one ParaView shows.
// Same arithmetic, same library sort, so the same points to the bit.
void rescale_colors(std::vector<ColorPoint>& colors, const ValueRange& range) {
  if (colors.size() == 1) {
    // ParaView spreads a single point over the whole range.
    colors.push_back(colors.front());
    colors.front().x = range.min;
    colors.back().x = range.max;
    return;
  }
  std::sort(colors.begin(), colors.end(), [](const ColorPoint& a, const ColorPoint& b) { return a.x < b.x; });
  const double first = colors.front().x, last = colors.back().x;
  const bool normalised = first == 0.0 && last == 1.0;
  for (ColorPoint& p : colors) {
    const double t = normalised ? p.x : last > first ? (p.x - first) / (last - first) : 0.0;
    p.x = t * range.width() + range.min;
  }
}

}  // namespace

std::vector<double> label_values(const Volume& volume, size_t limit) {
  const ValueRange range = data_range(volume);
  const std::vector<float> values = data_values(volume);
  if (values.empty()) return {};
  if (range.min != std::floor(range.min) || !(range.width() <= kMaxLabelSpan)) {
    std::ostringstream out;
    out << "a categorical transfer function needs integer labels spanning at most " << kMaxLabelSpan + 1
        << " values; the data range is " << range.min << ".." << range.max;
    throw_bad_input(volume.source, out.str());
  }
  std::vector<uint8_t> seen(size_t(range.width()) + 1, 0);
  for (float v : values) {
    if (double(v) != std::floor(double(v))) {
      std::ostringstream out;
      out << "value " << v << " is not an integer label (categorical transfer function)";
      throw_bad_input(volume.source, out.str());
    }
    seen[size_t(double(v) - range.min)] = 1;
  }
  std::vector<double> labels;
  for (size_t i = 0; i < seen.size(); i++) {
    if (!seen[i]) continue;
    if (labels.size() == limit) {
      throw_bad_input(volume.source, "holds more than " + std::to_string(limit) + " distinct labels");
    }
    labels.push_back(range.min + double(i));
  }
  return labels;
}

TransferFunction place_on_volume(TransferFunction tf, const Volume& volume, const PlacementParams& params) {
  const ValueRange range = placement_range(volume);
  if (tf.categorical) {
    // Also checks that the data are integer labels the renderers can classify.
    const std::vector<double> values = label_values(volume, size_t(kMaxLabelSpan) + 1);
    if (tf.indexed_colors.empty()) throw_bad_input(tf.name, "a categorical preset without colours");
    // No "Annotations": every value in the volume is a label, in increasing
    // order, as ParaView's "add active values" gives them.
    if (tf.labels.empty()) {
      for (size_t i = 0; i < values.size(); i++) {
        std::ostringstream text;
        text << values[i];
        tf.labels.push_back({values[i], tf.indexed_colors[i % tf.indexed_colors.size()], text.str()});
      }
    }
    if (!params.opacity.empty()) {
      tf.opacities = params.opacity;
    } else if (tf.opacities.empty()) {
      tf.opacities = default_opacity(range.min, range.max);
    }
    return tf;
  }
  const bool color_map = tf.opacities.empty();
  if (color_map && !params.absolute && !tf.colors.empty()) rescale_colors(tf.colors, range);
  if (!params.opacity.empty()) {
    tf.opacities = params.opacity;
  } else if (color_map) {
    tf.opacities = default_opacity(range.min, range.max);
  }
  return tf;
}

std::vector<OpacityPoint> parse_opacity_points(const std::string& text, const std::string& flag) {
  std::vector<OpacityPoint> points;
  for (size_t start = 0; start <= text.size();) {
    const size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    start = comma + 1;
    const size_t colon = item.find(':');
    if (colon == std::string::npos) throw_usage(flag, "expected X:OPACITY pairs separated by commas, got " + quote(item));
    auto number = [&](const std::string& part) {
      size_t used = 0;
      double v = 0;
      try {
        v = std::stod(part, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != part.size() || !std::isfinite(v)) throw_usage(flag, quote(part) + " is not a finite number");
      return v;
    };
    const double x = number(item.substr(0, colon));
    const double alpha = number(item.substr(colon + 1));
    if (alpha < 0 || alpha > 1) throw_usage(flag, "opacity " + quote(item.substr(colon + 1)) + " is outside [0, 1]");
    points.push_back({x, alpha, 0.5, 0.0});
  }
  if (points.empty()) throw_usage(flag, "no opacity points");
  std::stable_sort(points.begin(), points.end(), [](const OpacityPoint& a, const OpacityPoint& b) { return a.x < b.x; });
  return points;
}

namespace {

// FILE or FILE:NAME: the whole spec when it is a file, else the shortest
// prefix before a colon that is one (preset names hold spaces and brackets,
// rarely colons; paths rarely do).
std::optional<std::pair<std::string, std::string>> split_preset_spec(const std::string& spec) {
  std::error_code error;
  if (std::filesystem::is_regular_file(spec, error)) return std::pair{spec, std::string()};
  for (size_t colon = spec.find(':'); colon != std::string::npos; colon = spec.find(':', colon + 1)) {
    const std::string path = spec.substr(0, colon);
    if (!path.empty() && std::filesystem::is_regular_file(path, error)) return std::pair{path, spec.substr(colon + 1)};
  }
  return std::nullopt;
}

TransferFunction load_preset_spec(const std::string& path, const std::string& name) {
  const std::vector<TransferFunction> presets = load_preset_collection(path);
  if (!name.empty()) return select_preset(presets, name, path);
  if (presets.size() != 1) {
    throw_bad_input(path, "holds " + std::to_string(presets.size()) +
                              " presets; select one with FILE:NAME ('lamina presets " + path + "' lists them)");
  }
  return presets.front();
}

}  // namespace

std::vector<OpacityPoint> resolve_opacity(const std::string& spec, const std::string& flag) {
  if (spec.empty()) return {};
  if (const auto file = split_preset_spec(spec)) {
    const TransferFunction tf = load_preset_spec(file->first, file->second);
    if (tf.opacities.empty()) throw_bad_input(file->first, "preset " + quote(tf.name) + " has no \"Points\" (opacity)");
    return tf.opacities;
  }
  return parse_opacity_points(spec, flag);
}

TransferFunction resolve_transfer_function(const std::string& spec, const Volume& volume,
                                           const PlacementParams& params) {
  if (spec.empty()) return place_on_volume(*make_preset("default", volume), volume, params);
  if (spec == "auto") {
    TransferFunction tf = classify_automatically(make_histogram(volume)).transfer_function;
    tf.name = "auto";
    return place_on_volume(std::move(tf), volume, params);
  }
  if (std::optional<TransferFunction> preset = make_preset(spec, volume)) return place_on_volume(*preset, volume, params);
  if (const auto file = split_preset_spec(spec)) {
    return place_on_volume(load_preset_spec(file->first, file->second), volume, params);
  }
  std::string names;
  for (const std::string& n : preset_names()) names += (names.empty() ? "" : ", ") + n;
  throw_bad_input(spec, "not a transfer-function file, FILE:NAME, \"auto\" or a preset (" + names + ")");
}

}  // namespace lamina
