// The reference renderer against closed forms and independent computations (docs/spec.md 3, 4).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <iomanip>
#include <sstream>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <numbers>

#include "lamina/reference/reference.h"
#include "lamina/common/error.h"
#include "support/analytic_box.h"
#include "support/test_support.h"
#include "support/view_camera.h"
#include "lamina/volume/phantoms.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

// A measured figure for the test log, e.g. "3.2e-08".
std::string sci(double value) {
  std::ostringstream out;
  out << std::scientific << std::setprecision(2) << value;
  return out.str();
}

// An f32 volume whose sample (i, j, k) holds field(((i, j, k) + 0.5) * spacing).
Volume make_field_volume(const glm::ivec3& dims, const glm::dvec3& spacing,
                         const std::function<double(const glm::dvec3&)>& field) {
  Volume v;
  v.dims = dims;
  v.spacing = spacing;
  v.type = VoxelType::f32;
  v.source = "test field";
  v.voxels.resize(size_t(v.voxel_count()) * sizeof(float));
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        const float value = float(field((glm::dvec3(i, j, k) + 0.5) * spacing));
        std::memcpy(v.voxels.data() + v.index(i, j, k) * sizeof(float), &value, sizeof(float));
      }
  update_stored_range(v);
  return v;
}

// The point p clamped to the box spanned by the outermost sample centres,
// where a trilinear reconstruction reproduces a multilinear field exactly.
glm::dvec3 clamp_to_samples(const Volume& v, const glm::dvec3& p) {
  return glm::clamp(p, 0.5 * v.spacing, (glm::dvec3(v.dims) - 0.5) * v.spacing);
}

TransferFunction constant_tf(double alpha, const glm::dvec3& rgb, double unit_distance) {
  TransferFunction tf;
  tf.opacities = {{.x = 0, .alpha = alpha}, {.x = 1, .alpha = alpha}};
  tf.colors = {{.x = 0, .rgb = rgb}, {.x = 1, .rgb = rgb}};
  tf.opacity_unit_distance = unit_distance;
  return tf;
}

// Several narrow opacity peaks with distinct colours over [lo, hi]: a
// transfer function whose features are much finer than a voxel's value change.
TransferFunction narrow_peaks_tf(double lo, double hi, double half_width_fraction = 0.012) {
  TransferFunction tf;
  const double w = hi - lo, hw = half_width_fraction * w;
  const double centres[] = {0.15, 0.3, 0.5, 0.72};
  const double heights[] = {0.35, 0.6, 0.8, 0.95};
  const glm::dvec3 colours[] = {{1.0, 0.6, 0.4}, {0.9, 0.9, 0.8}, {0.3, 0.6, 1.0}, {1.0, 0.2, 0.1}};
  tf.opacities.push_back({.x = lo, .alpha = 0});
  for (int i = 0; i < 4; ++i) {
    const double c = lo + centres[i] * w;
    tf.opacities.push_back({.x = c - hw, .alpha = 0});
    tf.opacities.push_back({.x = c, .alpha = heights[i]});
    tf.opacities.push_back({.x = c + hw, .alpha = 0});
    tf.colors.push_back({.x = c - hw, .rgb = colours[i] * 0.5});
    tf.colors.push_back({.x = c + hw, .rgb = colours[i]});
  }
  tf.opacities.push_back({.x = hi, .alpha = 0});
  return tf;
}

// ReferenceParams with one option changed (designated initializers would skip shading_params).
ReferenceParams shaded() {
  ReferenceParams p;
  p.shading = true;
  return p;
}
ReferenceParams mip(bool on = true) {
  ReferenceParams p;
  p.mip = on;
  return p;
}
ReferenceParams on_threads(int threads) {
  ReferenceParams p;
  p.threads = threads;
  return p;
}

CameraParams view(double azimuth, double elevation, bool perspective, int width = 24, int height = 18,
                  double zoom = 1.0) {
  return {.azimuth = azimuth, .elevation = elevation, .zoom = zoom, .perspective = perspective, .width = width,
          .height = height};
}

// The world ray of pixel (x, y) in the volume's frame, and its exact chord through the box.
struct LocalRay {
  Ray ray;
  std::optional<RayInterval> span;
};
LocalRay local_ray(const Volume& v, const Camera& world_camera, int x, int y) {
  const Ray world = camera_ray(world_camera, x + 0.5, y + 0.5);
  // Moved into the box frame by hand (p_local = D^T (p - origin)), not by the renderer's path.
  LocalRay r;
  r.ray.origin = glm::transpose(v.direction) * (world.origin - v.origin);
  r.ray.direction = glm::transpose(v.direction) * world.direction;
  r.span = intersect_ray_box(r.ray, v.local_box());
  return r;
}

// ---------------------------------------------------------------------------

struct ConstantCase {
  glm::ivec3 dims;
  glm::dvec3 spacing;
  glm::dvec3 origin;
  glm::dmat3 direction{1.0};
};

TEST(ReferenceTest, ConstantBoxAlphaIsExactForEveryChord) {
  // alpha = 1 - (1 - a)^(L / d0), C = c alpha, with L the chord of each pixel's ray.
  const double a = 0.2, d0 = 0.9;
  const glm::dvec3 rgb(0.8, 0.4, 0.1);
  const glm::dmat3 rotated = glm::dmat3(glm::rotate(glm::dmat4(1.0), 0.6, glm::normalize(glm::dvec3(1, -2, 0.5))));
  const ConstantCase cases[] = {
      {{13, 7, 20}, {0.7, 1.3, 0.45}, {3, -2, 5}},
      {{9, 1, 4}, {1.0, 2.0, 3.0}, {0, 0, 0}},  // a one-sample axis
      {{6, 11, 8}, {1.1, 0.5, 0.9}, {-4, 1, 2}, rotated},
  };
  double worst = 0;
  int checked = 0;
  for (const ConstantCase& cc : cases) {
    Volume v = make_constant_box({.dims = cc.dims, .spacing = cc.spacing}, 0.5f);
    v.origin = cc.origin;
    v.direction = cc.direction;
    const TransferFunction tf = constant_tf(a, rgb, d0);
    const glm::dvec3 e = v.extent();
    // Axis views, an oblique one and one straight down the box diagonal.
    const double diagonal_azimuth = glm::degrees(std::atan2(e.x, e.z));
    const double diagonal_elevation = glm::degrees(std::asin(e.y / glm::length(e)));
    const std::pair<double, double> angles[] = {
        {0, 0}, {90, 0}, {0, 90}, {35, 20}, {-130, -40}, {diagonal_azimuth, diagonal_elevation}};
    for (bool perspective : {false, true})
      for (const auto& [az, el] : angles) {
        const Camera camera = make_volume_camera(v, view(az, el, perspective));
        const Image image = render_reference(v, tf, camera);
        for (int y = 0; y < camera.height; ++y)
          for (int x = 0; x < camera.width; ++x) {
            const LocalRay r = local_ray(v, camera, x, y);
            const double chord = r.span ? r.span->t_exit - r.span->t_enter : 0.0;
            const double alpha = 1 - std::pow(1 - a, chord / d0);
            const glm::vec4 p = image.at(x, y);
            const double error = std::max({std::abs(p.w - alpha), std::abs(p.x - rgb.x * alpha),
                                           std::abs(p.y - rgb.y * alpha), std::abs(p.z - rgb.z * alpha)});
            worst = std::max(worst, error);
            ++checked;
            ASSERT_LT(error, 1e-6) << "view " << az << "/" << el << (perspective ? " persp" : " ortho") << " pixel "
                                   << x << "," << y << " chord " << chord;
          }
      }
  }
  // Some rays must cross the box thickly enough to test something.
  EXPECT_GT(checked, 1000);
  RecordProperty("max_error", sci(worst));
}

TEST(ReferenceTest, CameraInsideTheBox) {
  const double a = 0.3, d0 = 1.0;
  const Volume v = make_constant_box({.dims = {20, 20, 20}, .spacing = {1.0, 1.0, 1.0}}, 1.0f);
  const TransferFunction tf = constant_tf(a, glm::dvec3(1.0), d0);
  // Eye at R / sin(15 deg) / 8 = 2.2 from the centre, inside the 20-unit cube.
  const Camera camera = make_volume_camera(v, view(25, 10, true, 33, 33, 8.0));
  ASSERT_TRUE(v.local_box().contains(camera.eye));
  const Image image = render_reference(v, tf, camera);
  EXPECT_FALSE(has_non_finite(image));
  EXPECT_DOUBLE_EQ(covered_fraction(image), 1.0);
  // The central ray runs from the eye through the centre to the far face.
  const Ray centre = camera_ray(camera, 16.5, 16.5);
  const glm::dvec3 d = centre.direction;
  double to_exit = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis)
    if (d[axis] != 0) to_exit = std::min(to_exit, ((d[axis] > 0 ? 20.0 : 0.0) - camera.eye[axis]) / d[axis]);
  EXPECT_NEAR(image.at(16, 16).w, 1 - std::pow(1 - a, to_exit / d0), 1e-6);
}

// G(x) = int_0^x -ln(1 - a(s(u))) du for the ramp s(u) = clamp(u, lo, hi), a(s) = k s.
double ramp_depth_primitive(double x, double k, double lo, double hi) {
  auto p = [&](double u) {  // int -ln(1 - k u) du = (w ln w - w) / k, w = 1 - k u
    const double w = 1 - k * u;
    return (w * std::log(w) - w) / k;
  };
  if (x <= lo) return -std::log(1 - k * lo) * x;
  const double at_lo = -std::log(1 - k * lo) * lo;
  if (x <= hi) return at_lo + p(x) - p(lo);
  return at_lo + p(hi) - p(lo) - std::log(1 - k * hi) * (x - hi);
}

TEST(ReferenceTest, LinearRampWithLinearOpacityMatchesClosedForm) {
  // s = x, a(s) = k s: tau = -ln(1 - k s) / d0, integrable in closed form along any ray.
  const glm::ivec3 dims(17, 9, 12);
  const glm::dvec3 spacing(1.5, 1.0, 2.0);
  const Volume v = make_field_volume(dims, spacing, [](const glm::dvec3& p) { return p.x; });
  const double width = dims.x * spacing.x, k = 0.9 / width, d0 = 2.0;
  TransferFunction tf;
  tf.opacities = {{.x = 0, .alpha = 0}, {.x = width, .alpha = k * width}};
  tf.colors = {{.x = 0, .rgb = {0.2, 0.7, 0.9}}, {.x = width, .rgb = {0.2, 0.7, 0.9}}};
  tf.opacity_unit_distance = d0;
  const double lo = 0.5 * spacing.x, hi = width - 0.5 * spacing.x;
  double worst = 0;
  for (bool perspective : {false, true})
    for (const auto& [az, el] : {std::pair{90.0, 0.0}, {60.0, 15.0}, {-75.0, -30.0}, {120.0, 50.0}}) {
      const Camera camera = make_volume_camera(v, view(az, el, perspective));
      const Image image = render_reference(v, tf, camera);
      for (int y = 0; y < camera.height; ++y)
        for (int x = 0; x < camera.width; ++x) {
          const LocalRay r = local_ray(v, camera, x, y);
          double alpha = 0;
          if (r.span) {
            const double x0 = r.ray.at(r.span->t_enter).x, x1 = r.ray.at(r.span->t_exit).x;
            // dt = dx / |d_x| along the ray.
            const double depth = std::abs(ramp_depth_primitive(x1, k, lo, hi) - ramp_depth_primitive(x0, k, lo, hi)) /
                                 std::abs(r.ray.direction.x) / d0;
            alpha = -std::expm1(-depth);
          }
          const double error = std::abs(image.at(x, y).w - alpha);
          worst = std::max(worst, error);
          ASSERT_LT(error, 1e-6) << az << "/" << el << " pixel " << x << "," << y;
          ASSERT_NEAR(image.at(x, y).y, 0.7 * alpha, 1e-6);
        }
    }
  RecordProperty("max_error", sci(worst));
}

TEST(ReferenceTest, GaussianExtinctionMatchesErf) {
  // tau(s) = kappa s through opacity points a(s) = 1 - exp(-kappa d0 s), on a
  // Gaussian blob with odd dims so the centre is a sample. Along an axis
  // through the centre the trilinear field is the piecewise-linear
  // interpolant of the 1D Gaussian samples, whose integral over the box is the
  // midpoint sum h sum g_i, equal to the erf closed form to ~1e-9 for sigma >> h.
  const glm::ivec3 dims(65, 57, 71);
  const glm::dvec3 spacing(0.5, 0.8, 0.6);
  const double sigma_fraction = 0.1;
  Volume v = make_gaussian_blob({.dims = dims, .spacing = spacing}, sigma_fraction);
  v.origin = glm::dvec3(-7, 3, 11);
  const glm::dvec3 e = v.extent();
  const double sigma = sigma_fraction * std::min({e.x, e.y, e.z});
  const double kappa = 1.2 / (sigma * std::sqrt(2 * std::numbers::pi)), d0 = 0.5 / kappa;
  TransferFunction tf;
  const int points = 1025;
  for (int i = 0; i < points; ++i) {
    const double s = double(i) / (points - 1);
    tf.opacities.push_back({.x = s, .alpha = -std::expm1(-kappa * d0 * s)});
  }
  tf.colors = {{.x = 0, .rgb = glm::dvec3(1.0)}, {.x = 1, .rgb = glm::dvec3(1.0)}};
  tf.opacity_unit_distance = d0;
  // The Gaussian's integral along axis a through the centre of a box of extent E.
  auto line_integral = [&](double extent) {
    return sigma * std::sqrt(2 * std::numbers::pi) * std::erf(extent / (2 * sigma * std::sqrt(2.0)));
  };
  double worst = 0;
  for (bool perspective : {false, true})
    for (const auto& [az, el, extent] : {std::tuple{0.0, 0.0, e.z}, {90.0, 0.0, e.x}, {0.0, 90.0, e.y}}) {
      const Camera camera = make_volume_camera(v, view(az, el, perspective, 5, 5));
      const Image image = render_reference(v, tf, camera);
      const double transmittance = std::exp(-kappa * line_integral(extent));
      const double error = std::abs((1 - image.at(2, 2).w) - transmittance);
      worst = std::max(worst, error);
      EXPECT_LT(error, 2e-6) << "axis view " << az << "/" << el << " T " << transmittance;
      EXPECT_GT(transmittance, 0.2);
      EXPECT_LT(transmittance, 0.5);
    }
  RecordProperty("max_error", sci(worst));
}

// ---------------------------------------------------------------------------
// An independent integration of SPEC 3 along one ray: a plain midpoint march
// with many tiny steps over an analytic field (no lattice, no cuts).
glm::dvec4 integrate_directly(const std::function<double(const glm::dvec3&)>& field, const TransferFunction& tf,
                              double d0, const Ray& ray, const RayInterval& span, int steps) {
  const double dt = (span.t_exit - span.t_enter) / steps;
  glm::dvec3 c(0.0);
  double t = 1;
  for (int i = 0; i < steps; ++i) {
    const double s = field(ray.at(span.t_enter + (i + 0.5) * dt));
    const double alpha = -std::expm1(-extinction(opacity_at(tf, s), d0) * dt);
    c += t * alpha * color_at(tf, s);
    t *= 1 - alpha;
  }
  return {c, 1 - t};
}

// A multilinear field: trilinear interpolation reproduces it exactly between
// the outermost sample centres, and its restriction to a line is a cubic.
double multilinear(const glm::dvec3& q, const glm::dvec3& e) {
  const glm::dvec3 u = q / e;
  return 0.9 * u.x * u.y * u.z + 0.5 * (1 - u.x) * (1 - u.y) + 0.3 * u.z * (1 - u.x) + 0.1 * u.y;
}

TEST(ReferenceTest, ObliqueRaysMatchDirectIntegration) {
  // A coarse grid (large cells), narrow peaks and colour ramps, perspective and oblique.
  const glm::ivec3 dims(5, 6, 7);
  const glm::dvec3 spacing(2.0, 1.5, 1.2);
  const glm::dvec3 e = glm::dvec3(dims) * spacing;
  Volume v = make_field_volume(dims, spacing, [&](const glm::dvec3& p) { return multilinear(p, e); });
  const TransferFunction tf = [&] {
    TransferFunction t = narrow_peaks_tf(0.0, 1.0, 0.02);
    t.opacity_unit_distance = 0.5;
    return t;
  }();
  const auto field = [&](const glm::dvec3& p) { return multilinear(clamp_to_samples(v, p), e); };
  double worst = 0;
  for (bool perspective : {false, true})
    for (const auto& [az, el] : {std::pair{30.0, 20.0}, {-110.0, 55.0}}) {
      const Camera camera = make_volume_camera(v, view(az, el, perspective, 9, 7));
      const Image image = render_reference(v, tf, camera);
      for (int y = 0; y < camera.height; ++y)
        for (int x = 0; x < camera.width; ++x) {
          const LocalRay r = local_ray(v, camera, x, y);
          const glm::dvec4 expected = r.span ? integrate_directly(field, tf, 0.5, r.ray, *r.span, 50000) : glm::dvec4(0);
          for (int c = 0; c < 4; ++c) {
            const double error = std::abs(image.at(x, y)[c] - expected[c]);
            worst = std::max(worst, error);
            ASSERT_LT(error, 1e-5) << az << "/" << el << " pixel " << x << "," << y << " channel " << c;
          }
        }
    }
  RecordProperty("max_error", sci(worst));
}

TEST(ReferenceTest, ConvergedOnTheCtHead) {
  // Halving the default step changes a high-frequency rendering by < 1e-5 RMSE.
  const std::string path = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Volume v = read_volume(path);
  const ValueRange range = data_range(v);
  const TransferFunction tf = narrow_peaks_tf(range.min, range.max);
  for (const ReferenceParams& base : {ReferenceParams{}, shaded()}) {
    const Camera camera = make_volume_camera(v, view(30, 20, true, 64, 64));
    ReferenceParams fine = base;
    fine.step = 0.5 * reference_step(v, tf);
    const Image coarse_image = render_reference(v, tf, camera, base);
    const Image fine_image = render_reference(v, tf, camera, fine);
    EXPECT_GT(covered_fraction(coarse_image, 0.05f), 0.2) << "the peaks must show something";
    const ErrorMetrics m = compare_images(coarse_image, fine_image);
    EXPECT_LT(m.rmse, 1e-5) << (base.shading ? "shaded" : "unshaded") << " max " << m.max_abs;
    RecordProperty(base.shading ? "rmse_shaded" : "rmse", sci(m.rmse));
  }
}

TEST(ReferenceTest, ShadingOfARampHasTheHeadlightColour) {
  // s = x: g = (g_x, 0, 0) with g_x > 0, so n = (-1, 0, 0) everywhere and
  // n.l = d_x for a ray of direction d. Constant colour and opacity, so the
  // pixel is the shaded colour times the constant-box alpha.
  const glm::ivec3 dims(10, 8, 9);
  const glm::dvec3 spacing(1.0, 1.2, 0.8);
  const Volume v = make_field_volume(dims, spacing, [](const glm::dvec3& p) { return p.x; });
  const double a = 0.25, d0 = 1.0;
  const glm::dvec3 rgb(0.8, 0.5, 0.2);
  TransferFunction tf = constant_tf(a, rgb, d0);
  const ShadingParams sp{.ambient = 0.25, .diffuse = 0.6, .specular = 0.3, .shininess = 12};
  ReferenceParams params = shaded();
  params.shading_params = sp;
  for (bool perspective : {false, true})
    for (const auto& [az, el] : {std::pair{-60.0, 0.0}, {90.0, 0.0}, {-90.0, 0.0}, {-30.0, 40.0}, {0.0, 90.0}}) {
      const Camera camera = make_volume_camera(v, view(az, el, perspective));
      const Image image = render_reference(v, tf, camera, params);
      int lit = 0;
      for (int y = 0; y < camera.height; ++y)
        for (int x = 0; x < camera.width; ++x) {
          const LocalRay r = local_ray(v, camera, x, y);
          if (!r.span) continue;
          const double alpha = 1 - std::pow(1 - a, (r.span->t_exit - r.span->t_enter) / d0);
          const double n_dot_l = std::max(0.0, r.ray.direction.x);
          lit += n_dot_l > 0.1;
          const glm::dvec3 shaded =
              rgb * (sp.ambient + sp.diffuse * n_dot_l) + glm::dvec3(sp.specular * std::pow(n_dot_l, sp.shininess));
          for (int c = 0; c < 3; ++c) {
            ASSERT_NEAR(image.at(x, y)[c], shaded[c] * alpha, 1e-6) << az << "/" << el << " pixel " << x << "," << y;
          }
          ASSERT_NEAR(image.at(x, y).w, alpha, 1e-6) << "shading must not change opacity";
        }
      if (az == -60.0) {
        EXPECT_GT(lit, 50);
      }
    }
}

TEST(ReferenceTest, ShadingWithoutAGradientIsAmbientPlusDiffuse) {
  const Volume v = make_constant_box({.dims = {8, 8, 8}, .spacing = {1.0, 1.0, 1.0}}, 3.0f);
  const glm::dvec3 rgb(0.3, 0.6, 0.9);
  const TransferFunction tf = constant_tf(0.4, rgb, 1.0);
  const Camera camera = make_volume_camera(v, view(20, 10, false, 9, 9));
  const Image image = render_reference(v, tf, camera, shaded());
  const LocalRay r = local_ray(v, camera, 4, 4);
  ASSERT_TRUE(r.span);
  const double alpha = 1 - std::pow(0.6, r.span->t_exit - r.span->t_enter);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(image.at(4, 4)[c], rgb[c] * (0.3 + 0.7) * alpha, 1e-6);
}

TEST(ReferenceTest, MipOfARampIsTheTransferFunctionAtTheLargestX) {
  const glm::ivec3 dims(12, 7, 9);
  const glm::dvec3 spacing(1.0, 1.5, 1.2);
  const Volume v = make_field_volume(dims, spacing, [](const glm::dvec3& p) { return p.x; });
  TransferFunction tf;
  tf.opacities = {{.x = 0, .alpha = 0.1}, {.x = 6, .alpha = 0.3}, {.x = 12, .alpha = 0.9}};
  tf.colors = {{.x = 0, .rgb = {0, 0, 1}}, {.x = 12, .rgb = {1, 0.5, 0}}};
  const double lo = 0.5, hi = 11.5;
  for (bool perspective : {false, true})
    for (const auto& [az, el] : {std::pair{0.0, 0.0}, {40.0, 25.0}, {-120.0, -35.0}}) {
      const Camera camera = make_volume_camera(v, view(az, el, perspective, 20, 16, 1.5));
      const Image image = render_reference(v, tf, camera, mip());
      int misses = 0;
      for (int y = 0; y < camera.height; ++y)
        for (int x = 0; x < camera.width; ++x) {
          const LocalRay r = local_ray(v, camera, x, y);
          glm::dvec4 expected(0.0);
          if (r.span) {
            const double m =
                std::clamp(std::max(r.ray.at(r.span->t_enter).x, r.ray.at(r.span->t_exit).x), lo, hi);
            const double alpha = opacity_at(tf, m);
            expected = glm::dvec4(color_at(tf, m) * alpha, alpha);
          } else {
            ++misses;
          }
          for (int c = 0; c < 4; ++c) {
            ASSERT_NEAR(image.at(x, y)[c], expected[c], 1e-6) << az << "/" << el << " pixel " << x << "," << y;
          }
        }
      if (!perspective && az == 0.0) {
        EXPECT_GT(misses, 0);
      }
    }
}

TEST(ReferenceTest, MipFindsTheMaximumInsideCells) {
  // On a coarse multilinear field the maximum along an oblique ray is often
  // inside a cell; sampling only at cell faces would miss it by ~1e-3.
  const glm::ivec3 dims(4, 5, 3);
  const glm::dvec3 spacing(3.0, 2.0, 4.0);
  const glm::dvec3 e = glm::dvec3(dims) * spacing;
  // A saddle: along lines where u_x + u_y is constant its maximum is interior.
  const auto saddle = [&](const glm::dvec3& q) {
    const glm::dvec3 u = q / e;
    return -(2 * u.x - 1) * (2 * u.y - 1) * (1 + 0.5 * u.z);
  };
  const Volume v = make_field_volume(dims, spacing, saddle);
  TransferFunction tf;
  tf.opacities = {{.x = -1.5, .alpha = 0}, {.x = 1.5, .alpha = 1}};
  tf.colors = {{.x = -1.5, .rgb = glm::dvec3(1.0)}, {.x = 1.5, .rgb = glm::dvec3(1.0)}};
  const Camera camera = make_volume_camera(v, view(37, 28, true, 15, 13));
  const Image image = render_reference(v, tf, camera, mip());
  double worst = 0;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const LocalRay r = local_ray(v, camera, x, y);
      if (!r.span) continue;
      // Dense samples of the exact field: the maximum to ~1e-9.
      double m = -1e9;
      const int n = 20000;
      for (int i = 0; i <= n; ++i) {
        const double t = r.span->t_enter + (r.span->t_exit - r.span->t_enter) * i / n;
        m = std::max(m, saddle(clamp_to_samples(v, r.ray.at(t))));
      }
      const double error = std::abs(image.at(x, y).w - opacity_at(tf, m));
      worst = std::max(worst, error);
      ASSERT_LT(error, 2e-6) << "pixel " << x << "," << y;
    }
  RecordProperty("max_error", sci(worst));
}

TEST(ReferenceTest, ThreadCountDoesNotChangeTheImage) {
  const Volume v = make_marschner_lobb({.dims = {24, 24, 24}});
  const TransferFunction tf = narrow_peaks_tf(0, 1);
  const Camera camera = make_volume_camera(v, view(20, 30, true, 32, 32));
  const Image one = render_reference(v, tf, camera, on_threads(1));
  const Image many = render_reference(v, tf, camera, on_threads(3));
  EXPECT_EQ(compare_images(one, many).max_abs, 0.0);
  EXPECT_GT(covered_fraction(one), 0.3);
}

TEST(ReferenceTest, RaysThatMissGiveZero) {
  const Volume v = make_constant_box({.dims = {4, 4, 4}}, 1.0f);
  const TransferFunction tf = constant_tf(0.5, glm::dvec3(1.0), 1.0);
  Camera camera = make_volume_camera(v, view(0, 0, false, 8, 8));
  camera.eye += 100.0 * camera.right;  // looking past the box
  for (bool on : {false, true}) {
    const Image image = render_reference(v, tf, camera, mip(on));
    EXPECT_EQ(covered_fraction(image, 0.0f), 0.0);
  }
}

}  // namespace
}  // namespace lamina

namespace lamina {
namespace {

// ReferenceParams::ray_end: a host's opaque surface at a per-pixel depth
// cuts each ray there. In a homogeneous box a ray composites
// A = 1 - (1 - a)^(L / d0) over the length L it crosses, so a ray ended at
// depth D inside the box composites its stretch from the front face to D, a
// surface in front of the box hides it, one behind changes nothing.
TEST(ReferenceRayEnd, AHomogeneousBoxCompositesOnlyTheStretchBeforeTheSurface) {
  constexpr int size = 32;
  constexpr double alpha = 0.05;
  const Volume volume = make_constant_box({.dims = {32, 32, 32}}, 1.0f);
  const TransferFunction tf = test::constant_tf(glm::dvec3(1.0), alpha, 1.0);
  for (const bool perspective : {false, true}) {
    SCOPED_TRACE(perspective ? "perspective" : "orthographic");
    const Camera camera = test::view_camera(volume, 0, 0, size, perspective, 1.6);
    const double front = camera.eye.z - 32.0;  // looking down -z at the box [0, 32]^3
    // Columns: a surface 8 units into the box, in front of it, behind it, none.
    const double depths[] = {front + 8.0, front - 1.0, camera.eye.z + 1.0, std::numeric_limits<double>::infinity()};
    ReferenceParams params;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) params.ray_end.push_back(float(depths[x * 4 / size]));
    const Image image = render_reference(volume, tf, camera, params);
    const Image whole = render_reference(volume, tf, camera);
    const int y = size / 2;
    for (int column = 0; column < 4; ++column) {
      const int x = column * size / 4 + size / 8;
      if (column >= 2) {  // behind the box, or no surface: the whole chord
        EXPECT_NEAR(image.at(x, y).w, whole.at(x, y).w, 1e-6) << "column " << column;
        continue;
      }
      const Ray ray = camera_ray(camera, x + 0.5, y + 0.5);
      const double cos_theta = glm::dot(ray.direction, camera.forward);
      const double expected = 1.0 - std::pow(1.0 - alpha, std::max(depths[column] - front, 0.0) / cos_theta);
      EXPECT_NEAR(image.at(x, y).w, expected, 1e-5) << "column " << column;
    }
  }
}

TEST(ReferenceRayEnd, RayEndsOfAnotherSizeAreRefused) {
  const Volume volume = make_constant_box({.dims = {8, 8, 8}}, 1.0f);
  ReferenceParams params;
  params.ray_end.assign(10, 1.0f);
  EXPECT_THROW(render_reference(volume, test::constant_tf(glm::dvec3(1.0), 0.1, 1.0), test::view_camera(volume, 0, 0, 16), params),
               Error);
}

}  // namespace
}  // namespace lamina
