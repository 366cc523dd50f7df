#include "transfer/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "common/error.h"

namespace lamina {

namespace {

// ---------------------------------------------------------------------------
// Segment shaping shared by opacity and colour (vtkPiecewiseFunction::GetTable
// and vtkColorTransferFunction::GetTable use the same scheme).
//
// Between point i and i + 1 the normalised position s = (x - x_i) / (x_i+1 - x_i)
// is first bent piecewise-linearly so that s = midpoint maps to 0.5. Then:
//   sharpness > 0.99: a step at the midpoint (value i below, value i + 1 at or after);
//   sharpness < 0.01: linear in the bent s;
//   else: s is pushed towards the ends, s' = 0.5 (2 s)^(1 + 10 sharpness) below 0.5
//   (mirrored above), and the value is the Hermite cubic through both ends with
//   equal end slopes t = (1 - sharpness) (y_i+1 - y_i):
//     y = h1 y_i + h2 y_i+1 + (h3 + h4) t,
//     h1 = 2s^3 - 3s^2 + 1, h2 = -2s^3 + 3s^2, h3 = s^3 - 2s^2 + s, h4 = s^3 - s^2.
enum class Shape { step_low, step_high, linear, hermite };

struct Shaped {
  Shape shape = Shape::linear;
  double s = 0;          // the shaped position in [0, 1]
  double sharpness = 0;  // of the segment (the first point's)
};

Shaped shape_segment(double x, double x1, double x2, double midpoint, double sharpness) {
  // VTK keeps the midpoint off the ends so the bend below never divides by zero.
  midpoint = std::clamp(midpoint, 0.00001, 0.99999);
  double s = (x - x1) / (x2 - x1);
  s = s < midpoint ? 0.5 * s / midpoint : 0.5 + 0.5 * (s - midpoint) / (1.0 - midpoint);
  if (sharpness > 0.99) return {s < 0.5 ? Shape::step_low : Shape::step_high, s, sharpness};
  if (sharpness < 0.01) return {Shape::linear, s, sharpness};
  const double power = 1.0 + 10.0 * sharpness;
  if (s < 0.5) {
    s = 0.5 * std::pow(2.0 * s, power);
  } else if (s > 0.5) {
    s = 1.0 - 0.5 * std::pow(2.0 * (1.0 - s), power);
  }
  return {Shape::hermite, s, sharpness};
}

double hermite(const Shaped& shaped, double y1, double y2) {
  const double s = shaped.s, ss = s * s, sss = ss * s;
  const double h1 = 2 * sss - 3 * ss + 1;
  const double h2 = -2 * sss + 3 * ss;
  const double h3 = sss - 2 * ss + s;
  const double h4 = sss - ss;
  const double t = (1.0 - shaped.sharpness) * (y2 - y1);
  return h1 * y1 + h2 * y2 + h3 * t + h4 * t;
}

// Index of the first point with x_i >= x (VTK walks the points while x > x_i),
// so a value exactly on a point takes that point's value and equal-x points
// make a discontinuity.
template <typename Point>
size_t segment_end(const std::vector<Point>& points, double x) {
  const auto it = std::lower_bound(points.begin(), points.end(), x,
                                   [](const Point& p, double value) { return p.x < value; });
  return size_t(it - points.begin());
}

// ---------------------------------------------------------------------------
// Colour spaces, as vtkMath converts them (sRGB primaries, D65 white
// X 0.9505, Y 1, Z 1.089, and the 7.787 linear toe of CIELAB).

glm::dvec3 rgb_to_hsv(const glm::dvec3& rgb) {
  const double cmax = std::max({rgb.x, rgb.y, rgb.z});
  const double cmin = std::min({rgb.x, rgb.y, rgb.z});
  const double v = cmax;
  const double s = v > 0.0 ? (cmax - cmin) / cmax : 0.0;
  if (s <= 0.0) return {0.0, s, v};
  double h;
  if (rgb.x == cmax) {
    h = (rgb.y - rgb.z) / (6.0 * (cmax - cmin));
  } else if (rgb.y == cmax) {
    h = 1.0 / 3.0 + (rgb.z - rgb.x) / (6.0 * (cmax - cmin));
  } else {
    h = 2.0 / 3.0 + (rgb.x - rgb.y) / (6.0 * (cmax - cmin));
  }
  if (h < 0.0) h += 1.0;
  return {h, s, v};
}

glm::dvec3 hsv_to_rgb(const glm::dvec3& hsv) {
  const double h = hsv.x, s = hsv.y, v = hsv.z;
  constexpr double sixth = 1.0 / 6.0, third = 1.0 / 3.0, two_thirds = 2.0 / 3.0, five_sixths = 5.0 / 6.0;
  // The fully saturated hue, one sextant of the colour wheel at a time.
  glm::dvec3 rgb;
  if (h > sixth && h <= third) {
    rgb = {(third - h) / sixth, 1.0, 0.0};
  } else if (h > third && h <= 0.5) {
    rgb = {0.0, 1.0, (h - third) / sixth};
  } else if (h > 0.5 && h <= two_thirds) {
    rgb = {0.0, (two_thirds - h) / sixth, 1.0};
  } else if (h > two_thirds && h <= five_sixths) {
    rgb = {(h - two_thirds) / sixth, 0.0, 1.0};
  } else if (h > five_sixths && h <= 1.0) {
    rgb = {1.0, 0.0, (1.0 - h) / sixth};
  } else {
    rgb = {1.0, h / sixth, 0.0};
  }
  return (s * rgb + (1.0 - s)) * v;
}

constexpr glm::dvec3 kWhite{0.9505, 1.000, 1.089};

glm::dvec3 rgb_to_lab(const glm::dvec3& rgb) {
  // sRGB transfer curve to linear light, then the sRGB-to-XYZ matrix.
  auto linear = [](double c) { return c > 0.04045 ? std::pow((c + 0.055) / 1.055, 2.4) : c / 12.92; };
  const double r = linear(rgb.x), g = linear(rgb.y), b = linear(rgb.z);
  const glm::dvec3 xyz{r * 0.4124 + g * 0.3576 + b * 0.1805,
                       r * 0.2126 + g * 0.7152 + b * 0.0722,
                       r * 0.0193 + g * 0.1192 + b * 0.9505};
  auto f = [](double t) { return t > 0.008856 ? std::cbrt(t) : 7.787 * t + 16.0 / 116.0; };
  const double fx = f(xyz.x / kWhite.x), fy = f(xyz.y / kWhite.y), fz = f(xyz.z / kWhite.z);
  return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

glm::dvec3 lab_to_rgb(const glm::dvec3& lab) {
  const double fy = (lab.x + 16.0) / 116.0;
  const double fx = lab.y / 500.0 + fy;
  const double fz = fy - lab.z / 200.0;
  auto f_inverse = [](double t) {
    const double cube = t * t * t;
    return cube > 0.008856 ? cube : (t - 16.0 / 116.0) / 7.787;
  };
  const glm::dvec3 xyz = kWhite * glm::dvec3(f_inverse(fx), f_inverse(fy), f_inverse(fz));
  glm::dvec3 rgb{xyz.x * 3.2406 + xyz.y * -1.5372 + xyz.z * -0.4986,
                 xyz.x * -0.9689 + xyz.y * 1.8758 + xyz.z * 0.0415,
                 xyz.x * 0.0557 + xyz.y * -0.2040 + xyz.z * 1.0570};
  for (int c = 0; c < 3; c++) {
    rgb[c] = rgb[c] > 0.0031308 ? 1.055 * std::pow(rgb[c], 1.0 / 2.4) - 0.055 : 12.92 * rgb[c];
  }
  // Out of gamut: scale the brightest channel down to 1, then clip negatives (as VTK).
  const double brightest = std::max({rgb.x, rgb.y, rgb.z});
  if (brightest > 1.0) rgb /= brightest;
  return glm::max(rgb, glm::dvec3(0.0));
}

// Moreland's "Msh" (2009): polar CIELAB, M the magnitude, s the angle from
// the L axis (saturation), h the hue angle.
glm::dvec3 lab_to_msh(const glm::dvec3& lab) {
  const double m = glm::length(lab);
  const double s = m > 0.001 ? std::acos(lab.x / m) : 0.0;
  const double h = s > 0.001 ? std::atan2(lab.z, lab.y) : 0.0;
  return {m, s, h};
}

glm::dvec3 msh_to_lab(const glm::dvec3& msh) {
  return {msh.x * std::cos(msh.y), msh.x * std::sin(msh.y) * std::cos(msh.z),
          msh.x * std::sin(msh.y) * std::sin(msh.z)};
}

double angle_between(double a1, double a2) {
  constexpr double pi = std::numbers::pi;
  double d = std::fmod(std::abs(a1 - a2), 2.0 * pi);
  return d > pi ? 2.0 * pi - d : d;
}

// A hue for an unsaturated end that keeps the perceptual rate of change near
// constant when interpolating towards the saturated colour `msh`.
double adjusted_hue(const glm::dvec3& msh, double unsaturated_m) {
  if (msh.x >= unsaturated_m - 0.1) return msh.z;
  const double spin = msh.y * std::sqrt(unsaturated_m * unsaturated_m - msh.x * msh.x) / (msh.x * std::sin(msh.y));
  // Spin away from hue 0, except for purples.
  return msh.z > -0.3 * std::numbers::pi ? msh.z + spin : msh.z - spin;
}

glm::dvec3 interpolate_diverging(double s, const glm::dvec3& rgb1, const glm::dvec3& rgb2) {
  glm::dvec3 msh1 = lab_to_msh(rgb_to_lab(rgb1));
  glm::dvec3 msh2 = lab_to_msh(rgb_to_lab(rgb2));
  // Two distinct saturated ends: pass through a neutral white halfway.
  if (msh1.y > 0.05 && msh2.y > 0.05 && angle_between(msh1.z, msh2.z) > 0.33 * std::numbers::pi) {
    const double m_mid = std::max({msh1.x, msh2.x, 88.0});
    if (s < 0.5) {
      msh2 = {m_mid, 0.0, 0.0};
      s = 2.0 * s;
    } else {
      msh1 = {m_mid, 0.0, 0.0};
      s = 2.0 * s - 1.0;
    }
  }
  // An unsaturated end has no meaningful hue: borrow one from the other end.
  if (msh1.y < 0.05 && msh2.y > 0.05) {
    msh1.z = adjusted_hue(msh2, msh1.x);
  } else if (msh2.y < 0.05 && msh1.y > 0.05) {
    msh2.z = adjusted_hue(msh1, msh2.x);
  }
  return lab_to_rgb(msh_to_lab((1.0 - s) * msh1 + s * msh2));
}

// HSV ends with HSVWrap on: interpolate hue the short way round the circle.
void wrap_hues(glm::dvec3& hsv1, glm::dvec3& hsv2) {
  if (std::abs(hsv1.x - hsv2.x) > 0.5) {
    if (hsv1.x > hsv2.x) {
      hsv1.x -= 1.0;
    } else {
      hsv2.x -= 1.0;
    }
  }
}

glm::dvec3 interpolate_color(ColorSpace space, const Shaped& shaped, const glm::dvec3& rgb1, const glm::dvec3& rgb2) {
  // Per component: linear or Hermite in the shaped position.
  auto blend = [&](const glm::dvec3& a, const glm::dvec3& b) {
    if (shaped.shape == Shape::linear) return (1.0 - shaped.s) * a + shaped.s * b;
    return glm::dvec3(hermite(shaped, a.x, b.x), hermite(shaped, a.y, b.y), hermite(shaped, a.z, b.z));
  };
  glm::dvec3 rgb;
  switch (space) {
    case ColorSpace::rgb:
      rgb = blend(rgb1, rgb2);
      break;
    case ColorSpace::hsv: {
      glm::dvec3 hsv1 = rgb_to_hsv(rgb1), hsv2 = rgb_to_hsv(rgb2);
      wrap_hues(hsv1, hsv2);
      glm::dvec3 hsv = blend(hsv1, hsv2);
      if (hsv.x < 0.0) hsv.x += 1.0;
      rgb = hsv_to_rgb(hsv);
      break;
    }
    case ColorSpace::lab:
      rgb = lab_to_rgb(blend(rgb_to_lab(rgb1), rgb_to_lab(rgb2)));
      break;
    case ColorSpace::diverging:
      // VTK has no Hermite form of the diverging map: it takes the shaped s as is.
      rgb = interpolate_diverging(shaped.s, rgb1, rgb2);
      break;
  }
  if (shaped.shape == Shape::hermite) rgb = glm::clamp(rgb, 0.0, 1.0);
  return rgb;
}

// ---------------------------------------------------------------------------
// Parsing.

std::string_view color_space_name(ColorSpace space) {
  switch (space) {
    case ColorSpace::rgb: return "RGB";
    case ColorSpace::hsv: return "HSV";
    case ColorSpace::lab: return "Lab";
    case ColorSpace::diverging: return "Diverging";
  }
  return "RGB";
}

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return text;
}

// nlohmann's messages start with "[json.exception.parse_error.101] "; keep the rest.
std::string json_problem(const nlohmann::json::exception& e) {
  std::string what = e.what();
  const size_t bracket = what.find("] ");
  if (what.rfind("[json.exception", 0) == 0 && bracket != std::string::npos) what = what.substr(bracket + 2);
  std::replace(what.begin(), what.end(), '\n', ' ');
  return what;
}

// A list of finite numbers whose length is a positive multiple of `stride`.
std::vector<double> number_list(const nlohmann::json& preset, const char* key, size_t stride,
                                const std::string& source) {
  if (!preset.contains(key)) throw_bad_input(source, std::string("no \"") + key + "\" list");
  const nlohmann::json& list = preset.at(key);
  if (!list.is_array()) throw_bad_input(source, std::string("\"") + key + "\" is not a list");
  if (list.empty()) throw_bad_input(source, std::string("\"") + key + "\" is empty");
  if (list.size() % stride != 0) {
    throw_bad_input(source, std::string("\"") + key + "\" holds " + std::to_string(list.size()) +
                                " numbers, not a multiple of " + std::to_string(stride));
  }
  std::vector<double> values;
  values.reserve(list.size());
  for (size_t i = 0; i < list.size(); i++) {
    if (!list[i].is_number()) {
      throw_bad_input(source, std::string("\"") + key + "\" entry " + std::to_string(i) + " is not a number");
    }
    const double v = list[i].get<double>();
    if (!std::isfinite(v)) {
      throw_bad_input(source, std::string("\"") + key + "\" entry " + std::to_string(i) + " is not finite");
    }
    values.push_back(v);
  }
  return values;
}

void check_unit(double v, const std::string& what, const std::string& source) {
  if (v < 0.0 || v > 1.0) {
    std::ostringstream out;
    out << what << " is " << v << ", outside [0, 1]";
    throw_bad_input(source, out.str());
  }
}

template <typename Point>
void check_sorted(const std::vector<Point>& points, const char* key, const std::string& source) {
  for (size_t i = 1; i < points.size(); i++) {
    if (points[i].x < points[i - 1].x) {
      std::ostringstream out;
      out << "\"" << key << "\" x values are not sorted: point " << i << " (x = " << points[i].x
          << ") comes after x = " << points[i - 1].x;
      throw_bad_input(source, out.str());
    }
  }
}

}  // namespace

double opacity_at(const TransferFunction& tf, double x) {
  const std::vector<OpacityPoint>& points = tf.opacities;
  if (points.empty()) return 0.0;
  const size_t end = segment_end(points, x);
  if (end == points.size()) return points.back().alpha;
  if (end == 0) return points.front().alpha;
  const OpacityPoint& p1 = points[end - 1];
  const OpacityPoint& p2 = points[end];
  const Shaped shaped = shape_segment(x, p1.x, p2.x, p1.midpoint, p1.sharpness);
  switch (shaped.shape) {
    case Shape::step_low: return p1.alpha;
    case Shape::step_high: return p2.alpha;
    case Shape::linear: return (1.0 - shaped.s) * p1.alpha + shaped.s * p2.alpha;
    case Shape::hermite: break;
  }
  // The Hermite curve may overshoot; keep it between the two point values.
  return std::clamp(hermite(shaped, p1.alpha, p2.alpha), std::min(p1.alpha, p2.alpha),
                    std::max(p1.alpha, p2.alpha));
}

glm::dvec3 color_at(const TransferFunction& tf, double x) {
  const std::vector<ColorPoint>& points = tf.colors;
  // VTK's NaN colour.
  if (std::isnan(x)) return {0.5, 0.0, 0.0};
  if (points.empty()) return glm::dvec3(0.0);
  const size_t end = segment_end(points, x);
  if (end == points.size()) return points.back().rgb;
  if (end == 0) return points.front().rgb;
  const ColorPoint& p1 = points[end - 1];
  const ColorPoint& p2 = points[end];
  const Shaped shaped = shape_segment(x, p1.x, p2.x, p1.midpoint, p1.sharpness);
  if (shaped.shape == Shape::step_low) return p1.rgb;
  if (shaped.shape == Shape::step_high) return p2.rgb;
  return interpolate_color(tf.color_space, shaped, p1.rgb, p2.rgb);
}

double opacity_unit_distance(const TransferFunction& tf, const Volume& volume) {
  if (tf.opacity_unit_distance) return *tf.opacity_unit_distance;
  return std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
}

double extinction(double alpha, double unit_distance) {
  if (!(alpha > 0.0)) return 0.0;
  // -ln(1 - a) through log1p, exact for the tiny opacities of thin media.
  return -std::log1p(-std::min(alpha, kMaxOpacity)) / unit_distance;
}

ValueRange defined_range(const TransferFunction& tf) {
  if (tf.colors.empty() && tf.opacities.empty()) return {};
  double lo = INFINITY, hi = -INFINITY;
  if (!tf.colors.empty()) {
    lo = std::min(lo, tf.colors.front().x);
    hi = std::max(hi, tf.colors.back().x);
  }
  if (!tf.opacities.empty()) {
    lo = std::min(lo, tf.opacities.front().x);
    hi = std::max(hi, tf.opacities.back().x);
  }
  return {lo, hi};
}

TransferFunction parse_transfer_function(std::string_view json, const std::string& source) {
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(json.begin(), json.end());
  } catch (const nlohmann::json::exception& e) {
    throw_bad_input(source, "not valid JSON: " + json_problem(e));
  }
  if (document.is_array()) {
    if (document.size() != 1) {
      throw_bad_input(source, "a preset list must hold exactly one preset, this one holds " +
                                  std::to_string(document.size()));
    }
    nlohmann::json first = std::move(document[0]);
    document = std::move(first);
  }
  if (!document.is_object()) throw_bad_input(source, "not a ParaView preset (expected a JSON object)");

  TransferFunction tf;
  if (document.contains("Name")) {
    if (!document["Name"].is_string()) throw_bad_input(source, "\"Name\" is not a string");
    tf.name = document["Name"].get<std::string>();
  }
  if (document.contains("ColorSpace")) {
    const nlohmann::json& space = document["ColorSpace"];
    if (!space.is_string()) throw_bad_input(source, "\"ColorSpace\" is not a string");
    const std::string name = lowercase(space.get<std::string>());
    if (name == "rgb") {
      tf.color_space = ColorSpace::rgb;
    } else if (name == "hsv") {
      tf.color_space = ColorSpace::hsv;
    } else if (name == "lab") {
      tf.color_space = ColorSpace::lab;
    } else if (name == "diverging") {
      tf.color_space = ColorSpace::diverging;
    } else {
      throw_bad_input(source, "unsupported \"ColorSpace\" " + quote(space.get<std::string>()) +
                                  " (RGB, HSV, Lab or Diverging)");
    }
  }
  if (document.contains("OpacityUnitDistance")) {
    const nlohmann::json& d = document["OpacityUnitDistance"];
    if (!d.is_number() || !std::isfinite(d.get<double>()) || d.get<double>() <= 0.0) {
      throw_bad_input(source, "\"OpacityUnitDistance\" must be a finite number > 0");
    }
    tf.opacity_unit_distance = d.get<double>();
  }

  const std::vector<double> rgb_points = number_list(document, "RGBPoints", 4, source);
  for (size_t i = 0; i < rgb_points.size(); i += 4) {
    ColorPoint p;
    p.x = rgb_points[i];
    p.rgb = {rgb_points[i + 1], rgb_points[i + 2], rgb_points[i + 3]};
    for (int c = 0; c < 3; c++) {
      check_unit(p.rgb[c], "\"RGBPoints\" point " + std::to_string(i / 4) + " colour", source);
    }
    tf.colors.push_back(p);
  }
  check_sorted(tf.colors, "RGBPoints", source);

  const std::vector<double> points = number_list(document, "Points", 4, source);
  for (size_t i = 0; i < points.size(); i += 4) {
    OpacityPoint p{points[i], points[i + 1], points[i + 2], points[i + 3]};
    const std::string which = "\"Points\" point " + std::to_string(i / 4);
    check_unit(p.alpha, which + " opacity", source);
    if (!(p.midpoint > 0.0 && p.midpoint < 1.0)) {
      std::ostringstream out;
      out << which << " midpoint is " << p.midpoint << ", outside (0, 1)";
      throw_bad_input(source, out.str());
    }
    check_unit(p.sharpness, which + " sharpness", source);
    tf.opacities.push_back(p);
  }
  check_sorted(tf.opacities, "Points", source);
  return tf;
}

TransferFunction load_transfer_function(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw_bad_input(path, std::filesystem::exists(path, error) ? "not a regular file" : "no such file");
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) throw_bad_input(path, "cannot open for reading");
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw_bad_input(path, "read failed");
  return parse_transfer_function(text.str(), path);
}

std::string to_json(const TransferFunction& tf) {
  nlohmann::json rgb_points = nlohmann::json::array();
  for (const ColorPoint& p : tf.colors) {
    for (double v : {p.x, p.rgb.x, p.rgb.y, p.rgb.z}) rgb_points.push_back(v);
  }
  nlohmann::json points = nlohmann::json::array();
  for (const OpacityPoint& p : tf.opacities) {
    for (double v : {p.x, p.alpha, p.midpoint, p.sharpness}) points.push_back(v);
  }
  nlohmann::json preset = {
      {"Name", tf.name},
      {"ColorSpace", color_space_name(tf.color_space)},
      {"RGBPoints", rgb_points},
      {"Points", points},
  };
  if (tf.opacity_unit_distance) preset["OpacityUnitDistance"] = *tf.opacity_unit_distance;
  // ParaView writes preset files as a list of presets.
  return nlohmann::json::array({preset}).dump(2) + "\n";
}

void save_transfer_function(const std::string& path, const TransferFunction& tf) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw_bad_input(path, "cannot open for writing");
  file << to_json(tf);
  file.close();
  if (!file) throw_bad_input(path, "write failed");
}

}  // namespace lamina
