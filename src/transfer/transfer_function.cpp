#include "lamina/transfer/transfer_function.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>

#include "lamina/common/error.h"
#include "lamina/transfer/color_spaces.h"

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

glm::dvec3 interpolate_color(ColorSpace space, bool hsv_wrap, const Shaped& shaped, const glm::dvec3& rgb1,
                             const glm::dvec3& rgb2) {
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
      if (hsv_wrap) wrap_hues(hsv1, hsv2);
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
    case ColorSpace::step:
      // Between two points the colour is the second's, whatever the shape.
      rgb = rgb2;
      break;
    case ColorSpace::ciede2000: {
      // The path position: the shaped s, or its Hermite curve from 0 to 1.
      const double s = shaped.shape == Shape::linear ? shaped.s : hermite(shaped, 0.0, 1.0);
      rgb = interpolate_ciede2000(s, rgb1, rgb2);
      break;
    }
  }
  if (shaped.shape == Shape::hermite) rgb = glm::clamp(rgb, 0.0, 1.0);
  return rgb;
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
  if (std::isnan(x)) return tf.nan_color;
  if (tf.categorical) {
    // vtkColorTransferFunction's indexed lookup: an exact label or the NaN colour.
    const Label* label = find_label(tf, x);
    return label ? label->rgb : tf.nan_color;
  }
  if (points.empty()) return glm::dvec3(0.0);
  const size_t end = segment_end(points, x);
  if (end == points.size()) return points.back().rgb;
  if (end == 0) return points.front().rgb;
  const ColorPoint& p1 = points[end - 1];
  const ColorPoint& p2 = points[end];
  const Shaped shaped = shape_segment(x, p1.x, p2.x, p1.midpoint, p1.sharpness);
  if (shaped.shape == Shape::step_low) return p1.rgb;
  if (shaped.shape == Shape::step_high) return p2.rgb;
  return interpolate_color(tf.color_space, tf.hsv_wrap, shaped, p1.rgb, p2.rgb);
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

const Label* find_label(const TransferFunction& tf, double x) {
  const auto it = std::lower_bound(tf.labels.begin(), tf.labels.end(), x,
                                   [](const Label& l, double value) { return l.value < value; });
  return it != tf.labels.end() && it->value == x ? &*it : nullptr;
}

}  // namespace lamina
