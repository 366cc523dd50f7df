// splat: the kernel table, the analytic box (calibration of the footprints),
// real CT against the reference, transparent voxels never drawn, and the
// frame-to-frame change over a rotation with and without sheet buffers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "lamina/common/error.h"
#include "lamina/reference/reference.h"
#include "lamina/render/footprint.h"
#include "render/render_test_support.h"
#include "lamina/render/splat.h"
#include "support/test_support.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/phantoms.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

const glm::dvec3 kColor(0.9, 0.55, 0.2);

RenderParams splat_params() { return {}; }

Image render_splat(const Volume& volume, const TransferFunction& tf, const Camera& camera, bool sheets = true,
                   FrameStats* stats = nullptr) {
  SplatRenderer renderer(test::shared_context(Backend::egl), SplatParams{sheets});
  renderer.set_volume(volume);
  renderer.set_transfer_function(tf);
  const FrameStats s = renderer.draw(camera, splat_params());
  if (stats) *stats = s;
  return renderer.read_image();
}

// The table is the truncated Gaussian's integral over depth: 0 before the
// kernel, rising with zeta, and its whole footprint integrates to 1 over the plane.
TEST(SplatKernel, TableIntegratesToOne) {
  const double R = kSplatRadius;
  EXPECT_NEAR(gaussian_mass_inside(R), 0.97070911346511, 1e-12);   // P(chi^2_3 <= 9)
  double plane = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double r = (i + 0.5) * R / n;
    plane += integrated_kernel(r, R) / (2 * std::numbers::pi) * 2 * std::numbers::pi * r * (R / n);
  }
  EXPECT_NEAR(plane, 1.0, 1e-6);
  EXPECT_EQ(integrated_kernel(0.5, -R), 0.0);
  EXPECT_EQ(integrated_kernel(R, 0.0), 0.0);
  for (double r : {0.0, 1.0, 2.5})
    for (double z = -R; z < R; z += 0.25) EXPECT_LE(integrated_kernel(r, z), integrated_kernel(r, z + 0.25));
  // The centre's whole column: exp(0) (Phi(R) - Phi(-R)) / P3.
  EXPECT_NEAR(integrated_kernel(0, R), std::erf(R / std::numbers::sqrt2) / gaussian_mass_inside(R), 1e-12);
  const KernelTable table = make_kernel_table(16, 32);
  EXPECT_EQ(table.values.size(), 16u * 32u);
  EXPECT_FLOAT_EQ(table.values[31 * 16], float(integrated_kernel(0, R)));
}

// The sheets' kernels are SPEC 1's clamped trilinear field: they sum to 1
// inside the box and to 0 outside it, and the field of the voxels' own x
// (v = i + 0.5) is x clamped to the outermost samples [0.5, n - 0.5].
TEST(SplatKernel, TrilinearKernelsAreTheClampedField) {
  const glm::ivec3 dims(3, 4, 1);
  uint32_t state = 12345;
  const auto uniform = [&](double lo, double hi) {
    state = state * 1664525u + 1013904223u;
    return lo + (hi - lo) * (state >> 8) / double(1 << 24);
  };
  for (int trial = 0; trial < 2000; ++trial) {
    const glm::dvec3 p(uniform(-0.5, 3.5), uniform(-0.5, 4.5), uniform(-0.5, 1.5));
    double weight = 0, field = 0;
    for (int k = -1; k <= dims.z; ++k)
      for (int j = -1; j <= dims.y; ++j)
        for (int i = -1; i <= dims.x; ++i) {
          const double w = field_kernel(p, {i, j, k}, dims);
          weight += w;
          field += w * (i + 0.5);
        }
    const bool inside = p.x >= 0 && p.y >= 0 && p.z >= 0 && p.x <= dims.x && p.y <= dims.y && p.z <= dims.z;
    EXPECT_NEAR(weight, inside ? 1.0 : 0.0, 1e-12) << p.x << " " << p.y << " " << p.z;
    if (inside) {
      EXPECT_NEAR(field, std::clamp(p.x, 0.5, dims.x - 0.5), 1e-12);
    }
  }
}

using test::BoxView;

class SplatBoxTest : public ::testing::TestWithParam<BoxView> {};

// Pixels at least `margin` pixels inside the box's silhouette.
std::vector<bool> interior(const Image& expected, int margin) {
  std::vector<bool> inside(expected.pixels.size(), false);
  for (int y = margin; y < expected.height - margin; ++y)
    for (int x = margin; x < expected.width - margin; ++x) {
      bool all = true;
      for (int dy = -margin; dy <= margin && all; ++dy)
        for (int dx = -margin; dx <= margin && all; ++dx) all = expected.at(x + dx, y + dy).w > 0;
      inside[size_t(y) * size_t(expected.width) + size_t(x)] = all;
    }
  return inside;
}

// A homogeneous box against the exact 1 - (1 - a)^(L / d0), over the whole
// image. With sheet buffers the trilinear kernels sum to 1 inside the box and
// to 0 outside it, and each sheet's sample stands for its stretch of the
// chord up to the faces, so the silhouette is as sharp as the box's and the
// image is the closed form up to float rounding (measured: whole image <=
// 1.8e-4, inside <= 3e-6; a kernel 2% too wide, a footprint leaking past a
// face or a missing chord end gives 1e-2 or more).
//
// Composited whole (Westover, for comparison) the Gaussians' tails blur the
// edge over their radius (3 sigma, 1.95 voxels: whole-image RMSE up to 0.05
// in the axis views), so only the pixels inside are bounded: along an axis
// the only error there is the ripple of the footprints' sum (+-0.3%,
// footprint.h), which moves the optical depth tau L ~ 1.2 by at most 0.004
// and A by at most 1.2e-3 (measured: 1.4e-3); in oblique views the kernels
// blur the creases of L too.
TEST_P(SplatBoxTest, MatchesTheExactChordOpacity) {
  const BoxView v = GetParam();
  const test::ChordBoxScene box = test::chord_box_scene(kColor, v);
  const Image& expected = box.expected;
  for (bool sheets : {true, false}) {
    FrameStats stats;
    const Image image = render_splat(box.volume, box.tf, box.camera, sheets, &stats);
    // The Gaussians reach 1.95 voxels of 1.6 = 3.1 world units past a face; at
    // this zoom a world unit is 80 / 58 pixels (more with perspective).
    const std::vector<bool> inside = interior(expected, v.perspective ? 7 : 5);
    double sum = 0, worst = 0;
    int count = 0;
    for (size_t i = 0; i < inside.size(); ++i) {
      if (!inside[i]) continue;
      const glm::vec4 e = glm::abs(image.pixels[i] - expected.pixels[i]);
      sum += glm::dot(e, e) / 4;
      worst = std::max({worst, double(e.x), double(e.y), double(e.z), double(e.w)});
      ++count;
    }
    const double rmse = std::sqrt(sum / std::max(count, 1));
    const ErrorMetrics whole = compare_images(image, expected);
    std::cout << "splat box " << v.name << (sheets ? " (sheets)" : " (no sheets)") << ": inside " << count
              << " pixels RMSE " << rmse << ", max " << worst << "; whole image RMSE " << whole.rmse << ", max "
              << whole.max_abs << "; " << stats.splats << " splats, " << stats.slices << " sheets\n";
    if (sheets) write_png(test::scratch_dir(std::string("splat-box-") + v.name) + "/splat.png", image, glm::vec3(0.0f));
    EXPECT_GT(count, 500);
    if (sheets) {
      EXPECT_LE(whole.rmse, 1e-3);
      EXPECT_LE(rmse, 1e-4);
    } else {
      EXPECT_LE(rmse, 2.5e-3);
      if (v.along_axis) {
        EXPECT_LE(worst, 2e-3);
      }
      EXPECT_LE(whole.rmse, 5e-2);
    }
    EXPECT_EQ(stats.splats, box.volume.voxel_count());
  }
}

INSTANTIATE_TEST_SUITE_P(Views, SplatBoxTest,
                         ::testing::Values(BoxView{"front", 0, 0, false, 1, true}, BoxView{"side", 90, 0, false, 1, true},
                                           BoxView{"top", 0, 90, false, 1, true}, BoxView{"oblique", 30, 20, false, 1},
                                           BoxView{"oblique2", -125, -40, false, 1.2},
                                           BoxView{"diagonal", 45, 35.264389682754654, false, 1},
                                           BoxView{"perspective", 30, 20, true, 1},
                                           // Sprites past GL_POINT_SIZE_RANGE: quads.
                                           BoxView{"zoomed_in", 30, 20, false, 40},
                                           BoxView{"perspective_close", -60, 35, true, 1.6}),
                         [](const auto& info) { return std::string(info.param.name); });

// Real CT against the reference, at the default 2 sheets per voxel. With
// sheet buffers the sheets are the reference's own field, classified after
// reconstruction, so the error is that of the Hermite slabs between the
// planes (measured: head 3.5e-4, engine 2.8e-4; point samples, as slice3d
// takes them, were at 1.1e-3 and 2.2e-4). Composited whole,
// Westover's order classifies the voxels before it reconstructs them with a
// Gaussian wider than the trilinear filter, so it cannot converge to the
// reference: its bounds are the measured errors with a margin, tight enough
// that a footprint scaled by sqrt(2) or a missing opacity correction fails them.
TEST(Splat, CtMatchesTheReference) {
  struct Case {
    const char* name;
    const char* file;
    double azimuth;
    double elevation;
    double sheets_bound;
    double whole_bound;
  };
  for (const Case& k : {Case{"head", "ct_head_vtk_headsq_64x64x93_i16.nrrd", 30, 15, 7e-4, 0.06},
                        Case{"engine", "ct_engine_256x256x128_u8.vti", -35, 25, 1e-3, 0.015}}) {
    const std::string path = test::data_file(k.file);
    const Volume volume = read_volume(path);
    const TransferFunction tf = std::string(k.name) == "head" ? *make_preset("ct-skin-bone", volume) : test::engine_tf();
    const Camera camera = test::view_camera(volume, k.azimuth, k.elevation, 96);
    const Image reference = render_reference(volume, tf, camera);
    const std::string dir = test::scratch_dir(std::string("splat-") + k.name);
    write_png(dir + "/reference.png", reference, glm::vec3(0.0f));
    for (bool sheets : {true, false}) {
      FrameStats stats;
      const Image image = render_splat(volume, tf, camera, sheets, &stats);
      const ErrorMetrics e = compare_images(image, reference);
      std::cout << "splat " << k.name << (sheets ? " (sheets)" : " (no sheets)") << ": RMSE " << e.rmse << ", p99 "
                << e.p99 << ", max " << e.max_abs << "; " << stats.splats << " of " << volume.voxel_count()
                << " voxels splatted, " << stats.slices << " sheets\n";
      write_png(dir + (sheets ? "/splat.png" : "/splat_no_sheets.png"), image, glm::vec3(0.0f));
      EXPECT_GT(covered_fraction(reference), 0.2);
      EXPECT_LE(e.rmse, sheets ? k.sheets_bound : k.whole_bound) << k.name << (sheets ? " sheets" : " no sheets");
      EXPECT_GT(stats.splats, 0);
      EXPECT_LT(stats.splats, volume.voxel_count()) << "transparent voxels were splatted";
    }
  }
}

// At the bench's sample distances (0.5 and 1 per voxel of the
// smallest spacing), view and presets, the sheets are no less accurate than
// slice2d at the same distance. Slice2d's planes cut every cell slab along
// one axis at its middle; image-aligned sheets fall anywhere in the cells,
// and taken as point samples they lost to it on the engine (0.0068 against
// 0.0057 at 1 per voxel, 512 x 512); the Hermite slabs between sheets win.
TEST(Splat, NoLessAccurateThanSlice2dAtTheSameSampleDistance) {
  for (const char* file : {"ct_engine_256x256x128_u8.vti", "ct_head_vtk_headsq_64x64x93_i16.nrrd"}) {
    const std::string path = test::data_file(file);
    const Volume volume = read_volume(path);
    const TransferFunction tf = resolve_transfer_function("default", volume);
    const Camera camera = test::view_camera(volume, 30, 20, 96);
    const Image reference = render_reference(volume, tf, camera);
    Context& context = test::shared_context(Backend::egl);
    auto splat = make_renderer(RenderMode::splat, context);
    auto slice2d = make_renderer(RenderMode::slice2d, context);
    for (VolumeRenderer* r : {splat.get(), slice2d.get()}) {
      r->set_volume(volume);
      r->set_transfer_function(tf);
    }
    const double spacing = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
    for (double spv : {0.5, 1.0}) {
      RenderParams params;
      params.sample_distance = spacing / spv;
      splat->draw(camera, params);
      slice2d->draw(camera, params);
      const double e_splat = compare_images(splat->read_image(), reference).rmse;
      const double e_slice2d = compare_images(slice2d->read_image(), reference).rmse;
      std::cout << file << " at " << spv << " per voxel: splat RMSE " << e_splat << ", slice2d " << e_slice2d << "\n";
      EXPECT_LE(e_splat, e_slice2d) << file << " at " << spv << " per voxel";
    }
  }
}

// The kernels the transfer function needs, rebuilt only when it changes:
// with sheet buffers every voxel at a corner of a cell (of the clamped field)
// whose range of values is not wholly transparent, found here cell by cell,
// and the rest of its 2 x 2 x 2 block; composited whole, the voxels it does
// not make transparent.
int64_t blocks_of_visible_cells(const Volume& volume, const std::vector<float>& values, const TransferTable& table) {
  const OpacityPrefix prefix = make_opacity_prefix(table);
  const glm::ivec3 n = volume.dims;
  std::vector<bool> needed(values.size(), false);
  for (int k = -1; k < n.z; ++k)
    for (int j = -1; j < n.y; ++j)
      for (int i = -1; i < n.x; ++i) {
        std::vector<size_t> corners;
        for (int c = 0; c < 8; ++c)
          corners.push_back(volume.index(std::clamp(i + (c & 1), 0, n.x - 1), std::clamp(j + (c >> 1 & 1), 0, n.y - 1),
                                         std::clamp(k + (c >> 2), 0, n.z - 1)));
        float lo = values[corners[0]], hi = lo;
        for (size_t c : corners) lo = std::min(lo, values[c]), hi = std::max(hi, values[c]);
        if (is_transparent(prefix, lo, hi)) continue;
        for (size_t c : corners) needed[c] = true;
      }
  int64_t kernels = 0;
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        bool block = false;
        for (int c = 0; c < 8; ++c) {
          const int x = (i & ~1) + (c & 1), y = (j & ~1) + (c >> 1 & 1), z = (k & ~1) + (c >> 2);
          block = block || (x < n.x && y < n.y && z < n.z && needed[volume.index(x, y, z)]);
        }
        kernels += block;
      }
  return kernels;
}

TEST(Splat, OnlyNeededVoxelsAreSplatted) {
  PhantomParams pp;
  pp.dims = {24, 20, 28};
  const Volume volume = make_gaussian_blob(pp, 0.2);
  const std::vector<float> values = data_values(volume);
  auto threshold_tf = [](double from) {
    TransferFunction tf;
    tf.colors = {ColorPoint{0.0, {1.0, 0.5, 0.2}}, ColorPoint{1.0, {1.0, 0.5, 0.2}}};
    tf.opacities = {OpacityPoint{0.0, 0.0}, OpacityPoint{from, 0.0}, OpacityPoint{1.0, 0.4}};
    tf.opacity_unit_distance = 1.0;
    return tf;
  };
  for (bool sheets : {true, false}) {
    SplatRenderer renderer(test::shared_context(Backend::egl), SplatParams{sheets});
    renderer.set_volume(volume);
    int64_t previous = volume.voxel_count();
    for (double from : {0.1, 0.5, 0.9}) {
      const TransferFunction tf = threshold_tf(from);
      renderer.set_transfer_function(tf);
      const TransferTable table = make_transfer_table(tf, volume);
      int64_t visible = 0;
      for (float v : values) visible += table_entry(table, v).w > 0;
      const int64_t needed = sheets ? blocks_of_visible_cells(volume, values, table) : visible;
      const FrameStats stats = renderer.draw(test::view_camera(volume, 20, 10, 48), splat_params());
      std::cout << (sheets ? "sheets" : "no sheets") << ", opacity from " << from << ": " << stats.splats << " of "
                << volume.voxel_count() << " voxels splatted, " << visible << " not transparent\n";
      EXPECT_EQ(renderer.kernel_count(), needed);
      EXPECT_EQ(stats.splats, needed);
      EXPECT_GE(needed, visible);
      EXPECT_LT(needed, previous);
      EXPECT_GT(visible, 0);
      previous = needed;
      EXPECT_GT(covered_fraction(renderer.read_image()), 0.0);
    }
  }
}

// The RMSE between two frames over the pixels `margin` pixels inside the
// reference's silhouette in both, where the picture should change only as
// slowly as the view: the moving silhouette itself changes by more than any
// pop and would hide it.
double change_inside(const Image& a, const Image& b, const Image& reference_a, const Image& reference_b,
                     int margin) {
  const std::vector<bool> in_a = interior(reference_a, margin), in_b = interior(reference_b, margin);
  double sum = 0;
  int count = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    if (!in_a[i] || !in_b[i]) continue;
    const glm::vec4 e = a.pixels[i] - b.pixels[i];
    sum += glm::dot(e, e) / 4;
    ++count;
  }
  return count > 0 ? std::sqrt(sum / count) : 0.0;
}

// The frame-to-frame changes inside the silhouette over a rotation in
// 1-degree steps, with sheet buffers, without, and of the reference.
struct RotationChanges {
  std::vector<double> steps[3];   // sheets, no sheets, reference

  double largest(int m) const { return *std::max_element(steps[m].begin(), steps[m].end()); }
  // The largest relative difference of mode m's steps from the reference's.
  double off_reference(int m) const {
    double worst = 0;
    for (size_t i = 0; i < steps[m].size(); ++i)
      worst = std::max(worst, std::abs(steps[m][i] - steps[2][i]) / steps[2][i]);
    return worst;
  }
  double median(int m) const {
    std::vector<double> v = steps[m];
    std::nth_element(v.begin(), v.begin() + ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
};

RotationChanges rotation_changes(const Volume& volume, const TransferFunction& tf, int size, double from,
                                 int frames) {
  Context& context = test::shared_context(Backend::egl);
  SplatRenderer with_sheets(context, SplatParams{true});
  SplatRenderer without_sheets(context, SplatParams{false});
  for (SplatRenderer* r : {&with_sheets, &without_sheets}) {
    r->set_volume(volume);
    r->set_transfer_function(tf);
  }
  RotationChanges changes;
  Image previous[3];
  for (int f = 0; f < frames; ++f) {
    const Camera camera = test::view_camera(volume, from + f, 0.5, size);
    Image frame[3];
    with_sheets.draw(camera, splat_params());
    frame[0] = with_sheets.read_image();
    without_sheets.draw(camera, splat_params());
    frame[1] = without_sheets.read_image();
    frame[2] = render_reference(volume, tf, camera);
    for (int m = 0; f > 0 && m < 3; ++m)
      changes.steps[m].push_back(change_inside(frame[m], previous[m], frame[2], previous[2], 4));
    for (int m = 0; m < 3; ++m) previous[m] = std::move(frame[m]);
  }
  return changes;
}

void print_changes(const std::string& name, const RotationChanges& c) {
  std::cout << name << ", frame-to-frame change inside over 1-degree steps (largest / median): sheets "
            << c.largest(0) << " / " << c.median(0) << ", no sheets " << c.largest(1) << " / " << c.median(1)
            << ", reference " << c.largest(2) << " / " << c.median(2) << "; sheets' steps off the reference's by <= "
            << c.off_reference(0) << "\n";
}

// Composited whole, kernels that overlap swap order when their depths cross,
// and on a regular lattice whole rows of them cross at once (at azimuth 0,
// all neighbours along x): where neighbours differ in colour the picture
// jumps by more than the turn moves it. Sheet buffers add every kernel's part
// of a plane before compositing it, so the order within a sheet does not
// matter and the sheets, anchored to the world, move smoothly with the view:
// step by step they change as the reference does (which changes more than
// the blurred Gaussians at every step: the one-voxel stripes are sharp).
// Stripes of alternating colour along x (one opacity, so only colour can pop)
// show it plainly: the step across azimuth 0 is the largest by far without
// sheets and no larger than any other with them.
TEST(Splat, SheetBuffersDoNotPopWhenTheViewTurns) {
  PhantomParams pp;
  pp.dims = {24, 24, 24};
  Volume stripes = make_constant_box(pp, 0.0f);
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 1; i < 24; i += 2) {
        const float one = 1.0f;
        std::memcpy(stripes.voxels.data() + stripes.index(i, j, k) * sizeof(float), &one, sizeof(float));
      }
  update_stored_range(stripes);
  TransferFunction tf;
  tf.colors = {ColorPoint{0.0, {0.1, 0.2, 1.0}}, ColorPoint{1.0, {1.0, 0.3, 0.1}}};
  tf.opacities = {OpacityPoint{0.0, 0.25}, OpacityPoint{1.0, 0.25}};
  tf.opacity_unit_distance = 1.0;
  const RotationChanges stripe = rotation_changes(stripes, tf, 64, -3.5, 8);
  print_changes("stripes", stripe);
  EXPECT_LE(stripe.largest(0), 1.1 * stripe.median(0));
  EXPECT_GE(stripe.largest(1), 1.3 * stripe.median(1));
  EXPECT_LE(stripe.off_reference(0), 0.05);

  // The head: skin and bone overlap little, so whole kernels barely pop; the
  // sheets change as the reference does.
  const std::string path = test::data_file("ct_head_vtk_headsq_64x64x93_i16.nrrd");
  const Volume head = read_volume(path);
  const RotationChanges h = rotation_changes(head, *make_preset("ct-skin-bone", head), 64, -3.5, 8);
  print_changes("head", h);
  EXPECT_LE(h.largest(0), 1.05 * h.largest(2));
  EXPECT_LE(h.off_reference(0), 0.05);
}

TEST(Splat, UnsupportedOptionsAreUsageErrors) {
  PhantomParams pp;
  pp.dims = {8, 8, 8};
  const Volume volume = make_gaussian_blob(pp);
  SplatRenderer renderer(test::shared_context(Backend::egl));
  EXPECT_THROW(renderer.draw(test::view_camera(volume, 0, 0, 16), splat_params()), Error);
  renderer.set_volume(volume);
  renderer.set_transfer_function(test::constant_tf(kColor, 0.1, 1.0));
  for (int option = 0; option < 3; ++option) {
    RenderParams params = splat_params();
    params.mip = option == 0;
    params.shading = option == 1;
    params.preintegrated = option == 2;
    try {
      renderer.draw(test::view_camera(volume, 0, 0, 16), params);
      ADD_FAILURE() << "no error for option " << option;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind, ErrorKind::usage);
    }
  }
}

}  // namespace
}  // namespace lamina
