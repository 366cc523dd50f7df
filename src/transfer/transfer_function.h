// Transfer functions (docs/spec.md section 2): ParaView colour-map preset JSON,
// evaluated exactly as VTK's vtkPiecewiseFunction / vtkColorTransferFunction.
//
// Three kinds of preset meet a volume (place_on_volume):
// - a full transfer function ("RGBPoints" and "Points", as lamina and the
//   viewer save them) is in data values and used as it is;
// - a colour map ("RGBPoints" only, as ParaView's own presets) is rescaled
//   to the volume's data range as ParaView applies a preset, unless
//   absolute, and gets ParaView's default opacity (a linear ramp 0 -> 1
//   over that range) or the opacity given with it;
// - a categorical preset ("IndexedColors", optional "Annotations") colours
//   the label values of an integer volume: label i takes colour i modulo
//   the colour count, values that are no label the NaN colour. Renderers
//   classify it per voxel (nearest neighbour), never blending two labels.
//
// Colour and opacity are functions of the data value (after the file's
// rescale), clamped outside the first and last point. a(x) is the opacity of
// a slab OpacityUnitDistance (d0) thick; the extinction is
//   tau(x) = -ln(1 - min(a(x), 1 - 1e-6)) / d0.
// Colour is not premultiplied.
#pragma once

#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lamina/volume/volume.h"

namespace lamina {

// step: each point's colour holds over the interval that ends at it (VTK's
// VTK_CTF_STEP); ciede2000: VTK's LAB_CIEDE2000, the shortest path between
// two colours under the CIEDE2000 metric on a 17^3 RGB grid, 8-bit colours.
enum class ColorSpace { rgb, hsv, lab, diverging, step, ciede2000 };

struct ColorPoint {
  double x = 0;
  glm::dvec3 rgb{0.0};
  double midpoint = 0.5;   // VTK's node midpoint and sharpness (ParaView presets leave them at 0.5, 0)
  double sharpness = 0.0;
};

struct OpacityPoint {
  double x = 0;
  double alpha = 0;
  double midpoint = 0.5;   // where, between this point and the next, the value is halfway
  double sharpness = 0.0;  // 0: linear ... 1: a step at the midpoint
};

// One category of a categorical preset.
struct Label {
  double value = 0;
  glm::dvec3 rgb{0.0};
  std::string annotation;
};

inline constexpr glm::dvec3 kVtkNanColor{0.5, 0.0, 0.0};

struct TransferFunction {
  std::string name;
  std::vector<ColorPoint> colors;       // sorted by x; empty for a categorical preset
  std::vector<OpacityPoint> opacities;  // sorted by x; empty: a colour map still to be placed
  ColorSpace color_space = ColorSpace::rgb;
  // HSV the short way round the hue circle ("HSVWrap"). Off as in
  // ParaView, whose presets mean HSV unwrapped ("Blue to Red Rainbow" runs
  // through green); VTK's own object defaults to on.
  bool hsv_wrap = false;
  std::optional<double> opacity_unit_distance;  // world units; absent: the volume's smallest spacing
  glm::dvec3 nan_color = kVtkNanColor;  // "NanColor": the colour of NaN and of values that are no label
  // Categorical ("IndexedColors"): the colours, and the labels once known
  // (from "Annotations", or from the volume's values by place_on_volume).
  bool categorical = false;
  std::vector<glm::dvec3> indexed_colors;
  std::vector<Label> labels;  // sorted by value, distinct
};

inline constexpr double kMaxOpacity = 1.0 - 1e-6;  // SPEC 2: opacity clamp before the log

// a(x): vtkPiecewiseFunction::GetValue.
double opacity_at(const TransferFunction& tf, double x);
// c(x): vtkColorTransferFunction::GetColor in tf.color_space.
glm::dvec3 color_at(const TransferFunction& tf, double x);
// The label whose value is x, or null (categorical transfer functions).
const Label* find_label(const TransferFunction& tf, double x);
// d0 for this volume.
double opacity_unit_distance(const TransferFunction& tf, const Volume& volume);
// tau = -ln(1 - min(alpha, 1 - 1e-6)) / d0.
double extinction(double alpha, double unit_distance);
// The data values where the transfer function is defined: [first point, last point] over both lists.
ValueRange defined_range(const TransferFunction& tf);

// "RGB", "HSV", "Lab", "Diverging", "Step" or "CIELAB", as presets write it.
std::string_view color_space_name(ColorSpace space);

// Parses ParaView preset JSON (an object or a one-element array). `source`
// names the file in error messages. Rejects NaN, unsorted points, alpha or
// colour outside [0, 1], midpoint outside (0, 1), sharpness outside [0, 1].
// "Points" may be absent (a colour map), "RGBPoints" too where
// "IndexedColors" is given (categorical).
TransferFunction parse_transfer_function(std::string_view json, const std::string& source);
TransferFunction load_transfer_function(const std::string& path);

// A ParaView preset file holds a list of presets (ParaView's own file holds
// all of its built-in ones). Every preset is parsed; an error names it by
// index and name.
std::vector<TransferFunction> parse_preset_collection(std::string_view json, const std::string& source);
std::vector<TransferFunction> load_preset_collection(const std::string& path);
// The preset called `name` (exact match), or a one-line error listing how
// many there are and the nearest names.
TransferFunction select_preset(const std::vector<TransferFunction>& presets, std::string_view name,
                               const std::string& source);

// How a preset meets a volume (see the top of this file).
struct PlacementParams {
  // Keep a colour map's own x values instead of rescaling it to the data range.
  bool absolute = false;
  // Opacity to use instead of the preset's own or the default ramp, in data
  // values (a categorical preset: per label value). Empty: none given.
  std::vector<OpacityPoint> opacity;
};

// ParaView's default opacity function (vtkSMTransferFunctionManager's
// PiecewiseFunction "Points" 0,0,0.5,0, 1,1,0.5,0) on [lo, hi].
std::vector<OpacityPoint> default_opacity(double lo, double hi);
// A full transfer function in data values, ready for the renderers.
TransferFunction place_on_volume(TransferFunction tf, const Volume& volume, const PlacementParams& params = {});
// The distinct values of an integer-valued volume, sorted (at most `limit`;
// a bad-input error past it or when a value is not an integer).
std::vector<double> label_values(const Volume& volume, size_t limit);
// Opacity points from "X:A,X:A,..." (data values, opacities in [0, 1]),
// sorted by X; a usage error naming `flag` when malformed.
std::vector<OpacityPoint> parse_opacity_points(const std::string& text, const std::string& flag);
// ParaView preset JSON, readable by parse_transfer_function and ParaView.
std::string to_json(const TransferFunction& tf);
void save_transfer_function(const std::string& path, const TransferFunction& tf);

// Built-in presets. They are written for the data range of the volume they
// are used with (see presets.cpp for how each one scales).
std::vector<std::string> preset_names();
std::optional<TransferFunction> make_preset(std::string_view name, const Volume& volume);

// What --tf accepts: a file path, FILE:NAME (one preset of a collection),
// a preset name, or "auto" (histogram peaks). With no spec, the default
// preset for the volume. The result is placed on the volume.
TransferFunction resolve_transfer_function(const std::string& spec, const Volume& volume,
                                           const PlacementParams& params = {});
// What --opacity accepts: "X:A,..." points or a preset FILE[:NAME] whose
// "Points" are taken as they are (data values). Empty spec: none.
std::vector<OpacityPoint> resolve_opacity(const std::string& spec, const std::string& flag);

}  // namespace lamina
