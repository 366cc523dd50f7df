#include "transfer/transfer_function.h"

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

// ---------------------------------------------------------------------------
// VTK's LAB_CIEDE2000 colour space (vtkCIEDE2000): both end colours are
// snapped to a 17^3 grid over the RGB cube, the shortest path between them
// through the grid (each node joined to its 26 neighbours, an edge as long
// as the CIEDE2000 difference of its two colours) is found with Dijkstra
// from the second colour, and the path becomes a Lab-interpolated colour
// function over its arc length in [0, 1], read as 8-bit colour.

constexpr int kGrid = 17;
using GridPosition = std::array<int, 3>;

GridPosition grid_position(const glm::dvec3& rgb) {
  return {int(rgb.x * (kGrid - 1) + 0.5), int(rgb.y * (kGrid - 1) + 0.5), int(rgb.z * (kGrid - 1) + 0.5)};
}

glm::dvec3 grid_rgb(const GridPosition& p) {
  return glm::dvec3(p[0], p[1], p[2]) / double(kGrid - 1);
}

int grid_index(const GridPosition& p) { return p[0] + kGrid * (p[1] + kGrid * p[2]); }

// CIEDE2000 colour difference (Sharma, Wu and Dalal 2005), k_L = k_C = k_H = 1.
double ciede2000_difference(const glm::dvec3& lab1, const glm::dvec3& lab2) {
  constexpr double pi = std::numbers::pi;
  constexpr double deg = pi / 180.0;
  const double pow25_7 = std::pow(25.0, 7.0);
  const double c_mean = 0.5 * (std::hypot(lab1.y, lab1.z) + std::hypot(lab2.y, lab2.z));
  const double g = 0.5 * (1.0 - std::sqrt(std::pow(c_mean, 7.0) / (std::pow(c_mean, 7.0) + pow25_7)));
  const double a1 = (1.0 + g) * lab1.y, a2 = (1.0 + g) * lab2.y;
  const double c1 = std::sqrt(a1 * a1 + lab1.z * lab1.z), c2 = std::sqrt(a2 * a2 + lab2.z * lab2.z);
  auto hue = [&](double b, double a) {
    if (b == 0.0 && a == 0.0) return 0.0;
    const double h = std::atan2(b, a);
    return h < 0.0 ? h + 2.0 * pi : h;
  };
  const double h1 = hue(lab1.z, a1), h2 = hue(lab2.z, a2);
  const double dl = lab2.x - lab1.x;
  const double dc = c2 - c1;
  const double c_product = c1 * c2;
  double dh = 0.0;
  if (c_product != 0.0) {
    dh = h2 - h1;
    if (dh < -pi) {
      dh += 2.0 * pi;
    } else if (dh > pi) {
      dh -= 2.0 * pi;
    }
  }
  const double d_big_h = 2.0 * std::sqrt(c_product) * std::sin(0.5 * dh);
  const double l_mean = 0.5 * (lab1.x + lab2.x);
  const double c_prime_mean = 0.5 * (c1 + c2);
  const double h_sum = h1 + h2;
  double h_mean = h_sum;
  if (c1 * c2 != 0.0) {
    if (std::fabs(h1 - h2) <= pi) {
      h_mean = 0.5 * h_sum;
    } else {
      h_mean = h_sum < 2.0 * pi ? 0.5 * (h_sum + 2.0 * pi) : 0.5 * (h_sum - 2.0 * pi);
    }
  }
  const double t = 1.0 - 0.17 * std::cos(h_mean - 30.0 * deg) + 0.24 * std::cos(2.0 * h_mean) +
                   0.32 * std::cos(3.0 * h_mean + 6.0 * deg) - 0.20 * std::cos(4.0 * h_mean - 63.0 * deg);
  const double d_theta = 30.0 * deg * std::exp(-std::pow((h_mean - 275.0 * deg) / (25.0 * deg), 2.0));
  const double r_c = 2.0 * std::sqrt(std::pow(c_prime_mean, 7.0) / (std::pow(c_prime_mean, 7.0) + pow25_7));
  const double s_l = 1.0 + 0.015 * std::pow(l_mean - 50.0, 2.0) / std::sqrt(20.0 + std::pow(l_mean - 50.0, 2.0));
  const double s_c = 1.0 + 0.045 * c_prime_mean;
  const double s_h = 1.0 + 0.015 * c_prime_mean * t;
  const double r_t = -std::sin(2.0 * d_theta) * r_c;
  const double el = dl / s_l, ec = dc / s_c, eh = d_big_h / s_h;
  return std::sqrt(std::pow(el, 2.0) + std::pow(ec, 2.0) + std::pow(eh, 2.0) + r_t * ec * eh);
}

// The grid graph: each node's Lab colour and the CIEDE2000 length of every
// edge to its neighbours, in VTK's visiting order (z, then y, then x) and
// direction (from the node being expanded), computed once.
struct ColorGrid {
  static constexpr int kCount = kGrid * kGrid * kGrid;
  struct Edge {
    int to = 0;
    double length = 0;
  };
  std::vector<GridPosition> position;
  std::vector<std::vector<Edge>> edges;

  ColorGrid() : position(kCount), edges(kCount) {
    std::vector<glm::dvec3> lab(kCount);
    for (int z = 0; z < kGrid; z++)
      for (int y = 0; y < kGrid; y++)
        for (int x = 0; x < kGrid; x++) {
          const int i = grid_index({x, y, z});
          position[size_t(i)] = {x, y, z};
          lab[size_t(i)] = rgb_to_lab(grid_rgb({x, y, z}));
        }
    for (int i = 0; i < kCount; i++) {
      const GridPosition& p = position[size_t(i)];
      for (int z = std::max(p[2] - 1, 0); z <= std::min(p[2] + 1, kGrid - 1); z++)
        for (int y = std::max(p[1] - 1, 0); y <= std::min(p[1] + 1, kGrid - 1); y++)
          for (int x = std::max(p[0] - 1, 0); x <= std::min(p[0] + 1, kGrid - 1); x++) {
            const int n = grid_index({x, y, z});
            if (n != i) edges[size_t(i)].push_back({n, ciede2000_difference(lab[size_t(i)], lab[size_t(n)])});
          }
    }
  }
};

// The shortest path's colours from `from` to `to` as a Lab colour function
// of the arc-length fraction.
TransferFunction ciede2000_path(const GridPosition& from, const GridPosition& to) {
  static const ColorGrid grid;
  std::vector<double> distance(ColorGrid::kCount, INFINITY);
  std::vector<int> previous(ColorGrid::kCount, -1);
  // Ordered by distance, then position, as VTK's std::set front: ties
  // resolve the same way, so the path is VTK's.
  std::set<std::pair<double, GridPosition>> front;
  distance[size_t(grid_index(to))] = 0.0;
  front.insert({0.0, to});
  while (!front.empty()) {
    const auto [d, p] = *front.begin();
    front.erase(front.begin());
    const int i = grid_index(p);
    for (const ColorGrid::Edge& e : grid.edges[size_t(i)]) {
      const double through = d + e.length;
      if (through < distance[size_t(e.to)]) {
        front.erase({distance[size_t(e.to)], grid.position[size_t(e.to)]});
        distance[size_t(e.to)] = through;
        previous[size_t(e.to)] = i;
        front.insert({through, grid.position[size_t(e.to)]});
      }
    }
  }
  TransferFunction path;
  path.color_space = ColorSpace::lab;
  const double length = distance[size_t(grid_index(from))];
  for (int i = grid_index(from);; i = previous[size_t(i)]) {
    path.colors.push_back({(length - distance[size_t(i)]) / length, grid_rgb(grid.position[size_t(i)])});
    if (i == grid_index(to)) break;
  }
  return path;
}

glm::dvec3 interpolate_ciede2000(double s, const glm::dvec3& rgb1, const glm::dvec3& rgb2) {
  const GridPosition from = grid_position(rgb1), to = grid_position(rgb2);
  glm::dvec3 rgb;
  if (from == to) {
    // A one-node path: VTK's function answers its only colour.
    rgb = grid_rgb(from);
  } else {
    // One Dijkstra per pair of grid colours, shared by every thread and table.
    static std::mutex mutex;
    static std::map<std::pair<int, int>, std::shared_ptr<const TransferFunction>> paths;
    const std::pair<int, int> key{grid_index(from), grid_index(to)};
    std::shared_ptr<const TransferFunction> path;
    {
      std::lock_guard<std::mutex> lock(mutex);
      auto it = paths.find(key);
      if (it == paths.end()) {
        // A bound on the memory (presets use tens of pairs; arbitrary input
        // could use millions); paths in use live on in their shared_ptr.
        if (paths.size() >= 4096) paths.clear();
        it = paths.emplace(key, std::make_shared<const TransferFunction>(ciede2000_path(from, to))).first;
      }
      path = it->second;
    }
    rgb = color_at(*path, s);
  }
  // vtkColorTransferFunction::MapValue: 8-bit channels.
  for (int c = 0; c < 3; c++) rgb[c] = double(static_cast<unsigned char>(rgb[c] * 255.0 + 0.5)) / 255.0;
  return rgb;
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

// ---------------------------------------------------------------------------
// Parsing.

std::string_view space_name(ColorSpace space) {
  switch (space) {
    case ColorSpace::rgb: return "RGB";
    case ColorSpace::hsv: return "HSV";
    case ColorSpace::lab: return "Lab";
    case ColorSpace::diverging: return "Diverging";
    case ColorSpace::step: return "Step";
    case ColorSpace::ciede2000: return "CIELAB";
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

std::string_view color_space_name(ColorSpace space) { return space_name(space); }

const Label* find_label(const TransferFunction& tf, double x) {
  const auto it = std::lower_bound(tf.labels.begin(), tf.labels.end(), x,
                                   [](const Label& l, double value) { return l.value < value; });
  return it != tf.labels.end() && it->value == x ? &*it : nullptr;
}

namespace {

nlohmann::json parse_json(std::string_view json, const std::string& source) {
  try {
    return nlohmann::json::parse(json.begin(), json.end());
  } catch (const nlohmann::json::exception& e) {
    throw_bad_input(source, "not valid JSON: " + json_problem(e));
  }
}

ColorSpace parse_color_space(const nlohmann::json& space, const std::string& source) {
  if (!space.is_string()) throw_bad_input(source, "\"ColorSpace\" is not a string");
  const std::string name = lowercase(space.get<std::string>());
  if (name == "rgb") return ColorSpace::rgb;
  if (name == "hsv") return ColorSpace::hsv;
  if (name == "lab") return ColorSpace::lab;
  if (name == "diverging") return ColorSpace::diverging;
  if (name == "step") return ColorSpace::step;
  // ParaView writes "CIELAB"; its proxy and VTK call the same space these.
  if (name == "cielab" || name == "lab/ciede2000" || name == "lab_ciede2000") return ColorSpace::ciede2000;
  throw_bad_input(source, "unsupported \"ColorSpace\" " + quote(space.get<std::string>()) +
                              " (RGB, HSV, Lab, Diverging, Step or CIELAB)");
}

glm::dvec3 parse_rgb(const std::vector<double>& v, size_t i, const std::string& what, const std::string& source) {
  const glm::dvec3 rgb{v[i], v[i + 1], v[i + 2]};
  for (int c = 0; c < 3; c++) check_unit(rgb[c], what + " colour", source);
  return rgb;
}

// ParaView writes each annotation as a pair: the value and its text.
std::vector<Label> parse_annotations(const nlohmann::json& list, const std::string& source) {
  if (!list.is_array()) throw_bad_input(source, "\"Annotations\" is not a list");
  if (list.size() % 2 != 0) throw_bad_input(source, "\"Annotations\" does not hold value/text pairs");
  std::vector<Label> labels;
  for (size_t i = 0; i < list.size(); i += 2) {
    const std::string which = "\"Annotations\" entry " + std::to_string(i / 2);
    const nlohmann::json& value = list[i];
    double x = 0;
    if (value.is_number()) {
      x = value.get<double>();
    } else if (value.is_string()) {
      const std::string text = value.get<std::string>();
      size_t used = 0;
      try {
        x = std::stod(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != text.size()) throw_bad_input(source, which + " value " + quote(text) + " is not a number");
    } else {
      throw_bad_input(source, which + " value is not a number");
    }
    if (!std::isfinite(x)) throw_bad_input(source, which + " value is not finite");
    // ParaView's own export writes numeric texts as numbers.
    const nlohmann::json& text = list[i + 1];
    if (!text.is_string() && !text.is_number()) throw_bad_input(source, which + " text is not a string");
    labels.push_back({x, glm::dvec3(0.0), text.is_string() ? text.get<std::string>() : text.dump()});
  }
  return labels;
}

// Colour i % n to label i (vtkColorTransferFunction's indexed lookup), then
// the labels sorted by value; a value given twice is an error.
void colour_labels(TransferFunction& tf, const std::string& source) {
  for (size_t i = 0; i < tf.labels.size(); i++) tf.labels[i].rgb = tf.indexed_colors[i % tf.indexed_colors.size()];
  std::stable_sort(tf.labels.begin(), tf.labels.end(), [](const Label& a, const Label& b) { return a.value < b.value; });
  for (size_t i = 1; i < tf.labels.size(); i++) {
    if (tf.labels[i].value == tf.labels[i - 1].value) {
      std::ostringstream out;
      out << "label value " << tf.labels[i].value << " is annotated twice";
      throw_bad_input(source, out.str());
    }
  }
}

TransferFunction parse_preset(const nlohmann::json& document, const std::string& source) {
  if (!document.is_object()) throw_bad_input(source, "not a ParaView preset (expected a JSON object)");
  TransferFunction tf;
  if (document.contains("Name")) {
    if (!document["Name"].is_string()) throw_bad_input(source, "\"Name\" is not a string");
    tf.name = document["Name"].get<std::string>();
  }
  if (document.contains("ColorSpace")) tf.color_space = parse_color_space(document["ColorSpace"], source);
  if (document.contains("HSVWrap")) {
    const nlohmann::json& wrap = document["HSVWrap"];
    if (!wrap.is_boolean() && !wrap.is_number_integer()) throw_bad_input(source, "\"HSVWrap\" is not true/false or 0/1");
    tf.hsv_wrap = wrap.is_boolean() ? wrap.get<bool>() : wrap.get<int64_t>() != 0;
  }
  if (document.contains("OpacityUnitDistance")) {
    const nlohmann::json& d = document["OpacityUnitDistance"];
    if (!d.is_number() || !std::isfinite(d.get<double>()) || d.get<double>() <= 0.0) {
      throw_bad_input(source, "\"OpacityUnitDistance\" must be a finite number > 0");
    }
    tf.opacity_unit_distance = d.get<double>();
  }
  if (document.contains("NanColor")) {
    const std::vector<double> nan = number_list(document, "NanColor", 3, source);
    if (nan.size() != 3) throw_bad_input(source, "\"NanColor\" must hold 3 numbers");
    tf.nan_color = parse_rgb(nan, 0, "\"NanColor\"", source);
  }

  if (document.contains("IndexedColors")) {
    tf.categorical = true;
    const std::vector<double> colors = number_list(document, "IndexedColors", 3, source);
    for (size_t i = 0; i < colors.size(); i += 3) {
      tf.indexed_colors.push_back(parse_rgb(colors, i, "\"IndexedColors\" entry " + std::to_string(i / 3), source));
    }
    if (document.contains("Annotations")) {
      tf.labels = parse_annotations(document["Annotations"], source);
      colour_labels(tf, source);
    }
  } else {
    if (document.contains("Annotations")) throw_bad_input(source, "\"Annotations\" without \"IndexedColors\"");
    if (!document.contains("RGBPoints")) throw_bad_input(source, "no \"RGBPoints\" list (nor \"IndexedColors\")");
    const std::vector<double> rgb_points = number_list(document, "RGBPoints", 4, source);
    for (size_t i = 0; i < rgb_points.size(); i += 4) {
      tf.colors.push_back({rgb_points[i], parse_rgb(rgb_points, i + 1, "\"RGBPoints\" point " + std::to_string(i / 4), source)});
    }
    check_sorted(tf.colors, "RGBPoints", source);
  }

  // Without "Points" a colour map: place_on_volume gives it an opacity.
  if (document.contains("Points")) {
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
  }
  return tf;
}

std::string read_file(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw_bad_input(path, std::filesystem::exists(path, error) ? "not a regular file" : "no such file");
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) throw_bad_input(path, "cannot open for reading");
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw_bad_input(path, "read failed");
  return text.str();
}

}  // namespace

TransferFunction parse_transfer_function(std::string_view json, const std::string& source) {
  nlohmann::json document = parse_json(json, source);
  if (document.is_array()) {
    if (document.size() != 1) {
      throw_bad_input(source, "a preset list must hold exactly one preset, this one holds " +
                                  std::to_string(document.size()) + " (select one with FILE:NAME)");
    }
    nlohmann::json first = std::move(document[0]);
    document = std::move(first);
  }
  return parse_preset(document, source);
}

TransferFunction load_transfer_function(const std::string& path) { return parse_transfer_function(read_file(path), path); }

std::vector<TransferFunction> parse_preset_collection(std::string_view json, const std::string& source) {
  const nlohmann::json document = parse_json(json, source);
  if (document.is_object()) return {parse_preset(document, source)};
  if (!document.is_array()) throw_bad_input(source, "not a ParaView preset file (expected a list of presets)");
  if (document.empty()) throw_bad_input(source, "the preset list is empty");
  std::vector<TransferFunction> presets;
  presets.reserve(document.size());
  for (size_t i = 0; i < document.size(); i++) {
    std::string which = source + ": preset " + std::to_string(i);
    const nlohmann::json& entry = document[i];
    if (entry.is_object() && entry.contains("Name") && entry["Name"].is_string()) {
      which += " " + quote(entry["Name"].get<std::string>());
    }
    presets.push_back(parse_preset(entry, which));
  }
  return presets;
}

std::vector<TransferFunction> load_preset_collection(const std::string& path) {
  return parse_preset_collection(read_file(path), path);
}

TransferFunction select_preset(const std::vector<TransferFunction>& presets, std::string_view name,
                               const std::string& source) {
  for (const TransferFunction& tf : presets)
    if (tf.name == name) return tf;
  // A case-insensitive match, when there is exactly one, is what was meant.
  const std::string wanted = lowercase(std::string(name));
  const TransferFunction* folded = nullptr;
  int matches = 0;
  for (const TransferFunction& tf : presets) {
    if (lowercase(tf.name) == wanted) {
      folded = &tf;
      matches++;
    }
  }
  if (matches == 1) return *folded;
  std::string similar;
  int shown = 0;
  for (const TransferFunction& tf : presets) {
    if (shown < 3 && !wanted.empty() && lowercase(tf.name).find(wanted.substr(0, 3)) != std::string::npos) {
      similar += (shown++ ? ", " : " (similar: ") + quote(tf.name);
    }
  }
  if (shown) similar += ")";
  throw_bad_input(source, "no preset named " + quote(name) + " among its " + std::to_string(presets.size()) +
                              similar + "; 'lamina presets " + source + "' lists them");
}

std::string to_json(const TransferFunction& tf) {
  nlohmann::json preset = {{"Name", tf.name}, {"ColorSpace", space_name(tf.color_space)}};
  if (tf.categorical) {
    nlohmann::json colors = nlohmann::json::array(), annotations = nlohmann::json::array();
    // One colour per label in label order, so the file needs no modulo.
    for (const Label& l : tf.labels) {
      for (double v : {l.rgb.x, l.rgb.y, l.rgb.z}) colors.push_back(v);
      std::ostringstream value;
      value.precision(17);
      value << l.value;
      annotations.push_back(value.str());
      annotations.push_back(l.annotation);
    }
    if (tf.labels.empty()) {
      for (const glm::dvec3& c : tf.indexed_colors)
        for (double v : {c.x, c.y, c.z}) colors.push_back(v);
    } else {
      preset["Annotations"] = annotations;
    }
    preset["IndexedColors"] = colors;
  } else {
    nlohmann::json rgb_points = nlohmann::json::array();
    for (const ColorPoint& p : tf.colors) {
      for (double v : {p.x, p.rgb.x, p.rgb.y, p.rgb.z}) rgb_points.push_back(v);
    }
    preset["RGBPoints"] = rgb_points;
  }
  if (!tf.opacities.empty()) {
    nlohmann::json points = nlohmann::json::array();
    for (const OpacityPoint& p : tf.opacities) {
      for (double v : {p.x, p.alpha, p.midpoint, p.sharpness}) points.push_back(v);
    }
    preset["Points"] = points;
  }
  preset["NanColor"] = {tf.nan_color.x, tf.nan_color.y, tf.nan_color.z};
  if (tf.hsv_wrap) preset["HSVWrap"] = true;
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

bool same_transfer_function(const TransferFunction& a, const TransferFunction& b) {
  auto same_color = [](const ColorPoint& p, const ColorPoint& q) {
    return p.x == q.x && p.rgb == q.rgb && p.midpoint == q.midpoint && p.sharpness == q.sharpness;
  };
  auto same_opacity = [](const OpacityPoint& p, const OpacityPoint& q) {
    return p.x == q.x && p.alpha == q.alpha && p.midpoint == q.midpoint && p.sharpness == q.sharpness;
  };
  auto same_label = [](const Label& p, const Label& q) { return p.value == q.value && p.rgb == q.rgb; };
  return a.color_space == b.color_space && a.hsv_wrap == b.hsv_wrap && a.opacity_unit_distance == b.opacity_unit_distance &&
         a.categorical == b.categorical &&
         std::equal(a.labels.begin(), a.labels.end(), b.labels.begin(), b.labels.end(), same_label) &&
         (!a.categorical || a.nan_color == b.nan_color) &&
         std::equal(a.colors.begin(), a.colors.end(), b.colors.begin(), b.colors.end(), same_color) &&
         std::equal(a.opacities.begin(), a.opacities.end(), b.opacities.begin(), b.opacities.end(), same_opacity);
}

}  // namespace lamina
