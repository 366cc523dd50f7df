// Isosurfaces drawn (docs/isosurfaces.md, "Surfaces drawn"): slice3d's frame
// with FrameParams::surface, through RenderSession (the mesh of
// surface/isosurface.h drawn, the volume's rays ending at it), against the
// reference (each ray's exact first crossing of the trilinear interpolant),
// with SPEC 5's metrics: the surface alone and inside a volume, on an analytic
// sphere and on the hydrogen orbital of data/. The sphere is held to the
// shaded slice3d tests' bound (RMSE 2e-3). On the orbital's finer features a
// few silhouette pixels flip whole (a grazing ray passes between the mesh's
// chord and the exact surface), so its RMSE bound is 1e-2 and its 99th
// percentile, which those pixels do not reach, is held to 5e-3.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "lamina/image/image.h"
#include "lamina/reference/reference.h"
#include "lamina/render/render_session.h"
#include "lamina/volume/array_volume.h"
#include "lamina/volume/readers.h"
#include "support/test_support.h"
#include "support/view_camera.h"

namespace lamina {
namespace {

constexpr int kSize = 128;

// A sphere of radius `radius` voxels in a cube of `n` samples: the field
// radius - |x - centre| (positive inside), so the isovalue 0 is the sphere.
std::shared_ptr<const Volume> sphere_volume(int n, double radius) {
  std::vector<uint8_t> bytes(size_t(n) * n * n * sizeof(float));
  float* v = reinterpret_cast<float*>(bytes.data());
  const double c = 0.5 * (n - 1);
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        v[(size_t(z) * n + y) * n + x] = float(radius - glm::length(glm::dvec3(x, y, z) - c));
  return std::make_shared<const Volume>(
      make_array_volume(VoxelBuffer(std::move(bytes)), VoxelType::f32, {n, n, n}, {.source = "sphere"}));
}

// Faint everywhere over [lo, hi]: the volume the surface sits inside.
TransferFunction faint_tf(double lo, double hi, double alpha) {
  TransferFunction tf;
  tf.name = "faint";
  tf.colors = {{lo, {0.3, 0.5, 1.0}}, {hi, {1.0, 0.4, 0.2}}};
  tf.opacities = {{lo, alpha}, {hi, alpha}};
  return tf;
}

struct SurfaceCase {
  const char* name;
  bool volume;        // the surface inside the volume, or alone
  double azimuth, elevation;
  bool perspective;
};

ErrorMetrics gl_against_reference(RenderSession& session, const std::shared_ptr<const Volume>& volume,
                                  const TransferFunction& tf, FrameParams params, const std::string& what,
                                  RenderMode mode = RenderMode::slice3d) {
  params.mode = mode;
  const Frame gl = session.render(volume, tf, params);
  params.mode = RenderMode::reference;
  const Frame reference = render_reference_frame(*volume, tf, params);
  const ErrorMetrics e = compare_images(gl.image, reference.image);
  std::cout << what << ": RMSE " << e.rmse << ", p99 " << e.p99 << ", max " << e.max_abs << ", PSNR " << e.psnr
            << " dB; " << gl.surface_triangles << " triangles, covered " << covered_fraction(reference.image) << "\n";
  EXPECT_GT(gl.surface_triangles, 0);
  return e;
}

FrameParams surface_frame(const SurfaceCase& c, double isovalue) {
  FrameParams params;
  params.camera = {.azimuth = c.azimuth, .elevation = c.elevation, .perspective = c.perspective,
                   .width = kSize, .height = kSize};
  params.surface.isovalues = {isovalue};
  params.surface.volume = c.volume;
  params.render.shading = true;
  return params;
}

constexpr SurfaceCase kCases[] = {{"alone", false, 30, 20, false},
                                  {"inside a volume", true, 30, 20, false},
                                  {"inside a volume, perspective", true, -50, 35, true}};

struct Bounds {
  double rmse = 0, p99 = 0;
};

// Each case of `cases` in `mode` against the reference, within `bounds`.
void expect_cases_match(const std::shared_ptr<const Volume>& volume, const TransferFunction& tf, double isovalue,
                        const std::string& name, std::vector<SurfaceCase> cases, RenderMode mode, Bounds bounds) {
  RenderSession session(Backend::osmesa);
  for (const SurfaceCase& c : cases) {
    const ErrorMetrics e = gl_against_reference(session, volume, tf, surface_frame(c, isovalue), name + " " + c.name, mode);
    EXPECT_LE(e.rmse, bounds.rmse) << name << " " << c.name;
    EXPECT_LE(e.p99, bounds.p99) << name << " " << c.name;
  }
}

TEST(SurfaceRender, ASphereMatchesTheReferenceAloneAndInsideAVolume) {
  expect_cases_match(sphere_volume(40, 14.3), faint_tf(-20, 15, 0.02), 0.0, "sphere",
                     {std::begin(kCases), std::end(kCases)}, RenderMode::slice3d, {2e-3, 1e-2});
}

// slice2d ends its rays at the surface the same way (its own bound against
// the reference is the shaded head's, 5e-3).
TEST(SurfaceRender, Slice2dEndsItsRaysAtTheSphere) {
  expect_cases_match(sphere_volume(40, 14.3), faint_tf(-20, 15, 0.02), 0.0, "slice2d sphere", {kCases[1], kCases[2]},
                     RenderMode::slice2d, {5e-3, 1e-2});
}

TEST(SurfaceRender, TheSphereCoversItsDiskAndHidesWhatIsBehindIt) {
  const auto volume = sphere_volume(40, 14.3);
  SurfaceCase alone = kCases[0];
  FrameParams params = surface_frame(alone, 0.0);
  params.mode = RenderMode::reference;
  const Frame surface = render_reference_frame(*volume, faint_tf(-20, 15, 0.02), params);
  // Orthographic: the disk's share of the image, pi r^2 over (2 R / zoom)^2 with R the box's half-diagonal.
  const double R = 0.5 * std::sqrt(3.0) * 40, expected = M_PI * 14.3 * 14.3 / (4 * R * R);
  EXPECT_NEAR(covered_fraction(surface.image), expected, 0.03 * expected);
  for (const glm::vec4& p : surface.image.pixels) ASSERT_TRUE(p.w == 0.0f || p.w == 1.0f) << "the surface is opaque";
  // Inside an opaque-enough volume the surface is hidden; inside a faint one
  // it shows, and the volume behind it adds nothing.
  params.surface.volume = true;
  const Frame faint = render_reference_frame(*volume, faint_tf(-20, 15, 0.02), params);
  const Frame dense = render_reference_frame(*volume, faint_tf(-20, 15, 1.0), params);
  const glm::vec4 centre_faint = faint.image.at(kSize / 2, kSize / 2), centre_dense = dense.image.at(kSize / 2, kSize / 2);
  EXPECT_FLOAT_EQ(centre_faint.w, 1.0f);
  EXPECT_GT(glm::length(glm::vec3(centre_faint) - glm::vec3(surface.image.at(kSize / 2, kSize / 2))), 0.01f);
  EXPECT_LT(glm::length(glm::vec3(centre_faint) - glm::vec3(surface.image.at(kSize / 2, kSize / 2))), 0.5f);
  EXPECT_GT(glm::length(glm::vec3(centre_dense) - glm::vec3(surface.image.at(kSize / 2, kSize / 2))), 0.1f);
}

TEST(SurfaceRender, TheHydrogenOrbitalMatchesTheReferenceAloneAndInsideAVolume) {
  const auto volume = std::make_shared<const Volume>(read_volume(test::data_file("sim_hydrogen_orbital_64x64x64_f32.vti")));
  expect_cases_match(volume, faint_tf(0.0, 1.0, 0.02), 0.05, "hydrogen orbital", {std::begin(kCases), std::end(kCases)},
                     RenderMode::slice3d, {1e-2, 5e-3});
}

TEST(SurfaceRender, BadIsovaluesAndModesAreRefusedInOneLine) {
  RenderSession session(Backend::osmesa);
  const auto volume = sphere_volume(8, 2.5);
  const TransferFunction tf = faint_tf(-5, 3, 0.1);
  FrameParams params = surface_frame(kCases[1], 100.0);
  try {
    session.render(volume, tf, params);
    ADD_FAILURE() << "an isovalue outside the data range was drawn";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind, ErrorKind::bad_input);
    EXPECT_NE(std::string(e.what()).find("outside the data range"), std::string::npos) << e.what();
  }
  params.surface.isovalues = {0.0};
  for (const RenderMode mode : {RenderMode::splat, RenderMode::shear_warp}) {
    params.mode = mode;
    EXPECT_THROW(check_frame_params(params), Error) << to_string(mode);
  }
  params.mode = RenderMode::slice3d;
  params.render.mip = true;
  EXPECT_THROW(check_frame_params(params), Error);
}

}  // namespace
}  // namespace lamina
