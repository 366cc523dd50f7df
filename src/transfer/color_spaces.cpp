#include "lamina/transfer/color_spaces.h"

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
#include "lamina/transfer/transfer_function.h"

namespace lamina {

// As vtkMath converts them: sRGB primaries, D65 white X 0.9505, Y 1, Z
// 1.089, and the 7.787 linear toe of CIELAB.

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

namespace {

constexpr glm::dvec3 kWhite{0.9505, 1.000, 1.089};

}  // namespace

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

namespace {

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

}  // namespace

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

namespace {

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

}  // namespace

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

}  // namespace lamina
