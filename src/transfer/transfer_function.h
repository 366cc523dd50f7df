// Transfer functions (SPEC.md section 2): ParaView colour-map preset JSON,
// evaluated exactly as VTK's vtkPiecewiseFunction / vtkColorTransferFunction.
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

#include "volume/volume.h"

namespace lamina {

enum class ColorSpace { rgb, hsv, lab, diverging };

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

struct TransferFunction {
  std::string name;
  std::vector<ColorPoint> colors;       // sorted by x
  std::vector<OpacityPoint> opacities;  // sorted by x
  ColorSpace color_space = ColorSpace::rgb;
  std::optional<double> opacity_unit_distance;  // world units; absent: the volume's smallest spacing
};

inline constexpr double kMaxOpacity = 1.0 - 1e-6;  // SPEC 2: opacity clamp before the log

// a(x): vtkPiecewiseFunction::GetValue.
double opacity_at(const TransferFunction& tf, double x);
// c(x): vtkColorTransferFunction::GetColor in tf.color_space.
glm::dvec3 color_at(const TransferFunction& tf, double x);
// d0 for this volume.
double opacity_unit_distance(const TransferFunction& tf, const Volume& volume);
// tau = -ln(1 - min(alpha, 1 - 1e-6)) / d0.
double extinction(double alpha, double unit_distance);
// The data values where the transfer function is defined: [first point, last point] over both lists.
ValueRange defined_range(const TransferFunction& tf);

// Parses ParaView preset JSON (an object or a one-element array). `source`
// names the file in error messages. Rejects NaN, unsorted points, alpha or
// colour outside [0, 1], midpoint outside (0, 1), sharpness outside [0, 1].
TransferFunction parse_transfer_function(std::string_view json, const std::string& source);
TransferFunction load_transfer_function(const std::string& path);
// ParaView preset JSON, readable by parse_transfer_function and ParaView.
std::string to_json(const TransferFunction& tf);
void save_transfer_function(const std::string& path, const TransferFunction& tf);

// Built-in presets. They are written for the data range of the volume they
// are used with (see presets.cpp for how each one scales).
std::vector<std::string> preset_names();
std::optional<TransferFunction> make_preset(std::string_view name, const Volume& volume);

// What --tf accepts: a file path, a preset name, or "auto" (histogram peaks).
// With no spec, the default preset for the volume.
TransferFunction resolve_transfer_function(const std::string& spec, const Volume& volume);

}  // namespace lamina
