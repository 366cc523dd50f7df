// Degenerate and extreme inputs: views along the axes and the box diagonal,
// planes through vertices and edges, volumes 1x1x1 to 1x512x512, spacing
// ratios of 1:1000, zoom 1e-3 and 1e3, 1 and 8192 slices, opacity 0 and
// 1 - 1e-9, float data of range 1e-30 and 1e30, constant data, and NaN/Inf
// voxels (SPEC 1: rejected with a bad-input error). Each renders without
// NaN and with a result checked against the exact or the reference image.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <glm/trigonometric.hpp>
#include <iostream>
#include <limits>
#include <sstream>

#include "lamina/common/error.h"
#include "lamina/geometry/slicing.h"
#include "lamina/reference/reference.h"
#include "stress/stress_support.h"
#include "support/test_support.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

TransferFunction ramp_tf(double lo = 0.0, double hi = 1.0) {
  TransferFunction tf;
  tf.name = "ramp";
  tf.colors = {ColorPoint{lo, {0.2, 0.4, 0.9}}, ColorPoint{hi, {1.0, 0.6, 0.1}}};
  tf.opacities = {OpacityPoint{lo, 0.0}, OpacityPoint{hi, 0.6}};
  return tf;
}

TransferFunction constant_tf(const glm::dvec3& rgb, double alpha) {
  TransferFunction tf;
  tf.name = "constant";
  tf.colors = {ColorPoint{-1e6, rgb}, ColorPoint{1e6, rgb}};
  tf.opacities = {OpacityPoint{-1e6, alpha}, OpacityPoint{1e6, alpha}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

// The exact picture of a homogeneous box: A = 1 - (1 - a)^(L / d0) per pixel, C = c A.
Image exact_box(const Volume& volume, const Camera& world_camera, const glm::dvec3& rgb, double alpha,
                double unit_distance) {
  const Camera camera = camera_in_volume_frame(world_camera, volume);
  const double a = std::min(alpha, kMaxOpacity);
  Image image(camera.width, camera.height);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const auto hit = intersect_ray_box(camera_ray(camera, x + 0.5, y + 0.5), volume.local_box(), 0.0);
      if (!hit) continue;
      const double opacity = 1 - std::pow(1 - a, (hit->t_exit - hit->t_enter) / unit_distance);
      image.at(x, y) = glm::vec4(glm::vec3(rgb * opacity), float(opacity));
    }
  return image;
}

Camera view(const Volume& volume, double azimuth, double elevation, int size = 24, double zoom = 1,
            bool perspective = false) {
  return make_volume_camera(volume, {.azimuth = azimuth, .elevation = elevation, .zoom = zoom,
                                     .perspective = perspective, .width = size, .height = size});
}

double max_channel(const Image& image) {
  double m = 0;
  for (const glm::vec4& p : image.pixels) m = std::max({m, double(p.x), double(p.y), double(p.z), double(p.w)});
  return m;
}

// slice3d at `spv` samples per voxel against the reference; returns the error.
ErrorMetrics against_reference(const Volume& volume, const TransferFunction& tf, const Camera& camera,
                               double spv = 8) {
  RenderParams params;
  params.sample_distance = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z}) / spv;
  const Image image = test::render_slice3d(volume, tf, camera, params);
  EXPECT_FALSE(has_non_finite(image));
  return compare_images(image, render_reference(volume, tf, camera));
}

const glm::dvec3 kColour(0.9, 0.55, 0.2);

TEST(Degenerate, ViewsAlongTheAxesAndTheDiagonal) {
  PhantomParams p;
  p.dims = {17, 9, 5};
  p.spacing = {0.7, 1.3, 2.1};
  const Volume blob = make_gaussian_blob(p, 0.3);
  const Volume box = make_constant_box(p);
  const glm::dvec3 e = glm::normalize(box.extent());
  const double diagonal_azimuth = glm::degrees(std::atan2(e.x, e.z)), diagonal_elevation = glm::degrees(std::asin(e.y));
  const std::pair<double, double> views[] = {{0, 0},   {90, 0},  {180, 0}, {-90, 0},
                                             {0, 90},  {0, -90}, {diagonal_azimuth, diagonal_elevation},
                                             {diagonal_azimuth + 180, -diagonal_elevation}};
  for (const auto& [azimuth, elevation] : views)
    for (bool perspective : {false, true}) {
      SCOPED_TRACE("az " + std::to_string(azimuth) + " el " + std::to_string(elevation) +
                   (perspective ? " perspective" : ""));
      const Camera camera = view(box, azimuth, elevation, 24, 1, perspective);
      // 24x24 pixels weigh the silhouette, where chords are shorter than a
      // sample distance, more than the 96x80 of tests/render: up to 1.1e-3 here.
      const Image image = test::render_slice3d(box, constant_tf(kColour, 0.05), camera);
      EXPECT_LE(compare_images(image, exact_box(box, camera, kColour, 0.05, 1.0)).rmse, 2e-3);
      const ErrorMetrics e = against_reference(blob, ramp_tf(), camera);
      EXPECT_LE(e.rmse, 2e-3);
    }
}

TEST(Degenerate, PlanesThroughVerticesEdgesAndFaces) {
  const Box box{glm::dvec3(0.0), glm::dvec3(3, 2, 1)};
  const glm::dvec3 diagonal = glm::normalize(glm::dvec3(1, 1, 1));
  // Touching a single corner: nothing to draw.
  EXPECT_TRUE(slice_polygon(box, {diagonal, 0.0}).empty());
  EXPECT_TRUE(slice_polygon(box, {diagonal, glm::dot(diagonal, box.max)}).empty());
  // Through the corners (3,0,0), (0,2,0)... one at a time: a valid polygon holding that corner once.
  for (const glm::dvec3 corner : {glm::dvec3(3, 0, 0), glm::dvec3(0, 2, 0), glm::dvec3(0, 0, 1), glm::dvec3(3, 2, 0),
                                  glm::dvec3(0, 2, 1), glm::dvec3(3, 0, 1)}) {
    const Plane plane{diagonal, glm::dot(diagonal, corner)};
    const std::vector<glm::dvec3> poly = slice_polygon(box, plane);
    ASSERT_GE(poly.size(), 3u);
    int hits = 0;
    for (size_t i = 0; i < poly.size(); ++i) {
      hits += glm::length(poly[i] - corner) < 1e-12;
      EXPECT_GT(glm::length(poly[i] - poly[(i + 1) % poly.size()]), 1e-12) << "repeated vertex";
      EXPECT_NEAR(glm::dot(diagonal, poly[i]), plane.offset, 1e-12);
    }
    EXPECT_EQ(hits, 1);
    EXPECT_GT(polygon_area(poly, diagonal), 0);
  }
  // Along an edge: touching only the edge gives nothing, cutting through it a rectangle.
  const glm::dvec3 edge_normal = glm::normalize(glm::dvec3(1, 1, 0));
  EXPECT_TRUE(slice_polygon(box, {edge_normal, 0.0}).empty());
  const std::vector<glm::dvec3> through_edge = slice_polygon(box, {edge_normal, glm::dot(edge_normal, glm::dvec3(3, 0, 0))});
  ASSERT_EQ(through_edge.size(), 4u);
  EXPECT_NEAR(polygon_area(through_edge, edge_normal), std::sqrt(8.0) * 1.0, 1e-12);   // the diagonal of the 2x2 end, 1 deep
  // Coincident with a face: the face.
  const std::vector<glm::dvec3> face = slice_polygon(box, {glm::dvec3(0, 0, 1), 0.0});
  ASSERT_EQ(face.size(), 4u);
  EXPECT_NEAR(polygon_area(face, glm::dvec3(0, 0, 1)), 6.0, 1e-12);
  // The lattice never draws a grazing plane: a diagonal lattice through the corners holds none of them.
  const SliceLattice lattice = make_slice_lattice(box, diagonal, glm::dot(diagonal, box.max) / 4);
  EXPECT_EQ(lattice.first, 1);
  EXPECT_EQ(lattice.last, 3);
}

TEST(Degenerate, TinyAndThinVolumes) {
  struct Case {
    glm::ivec3 dims;
    const char* phantom;
  };
  for (const Case c : {Case{{1, 1, 1}, "box"}, Case{{1, 1, 64}, "blob"}, Case{{2, 2, 2}, "blob"},
                       Case{{1, 512, 512}, "shell"}}) {
    SCOPED_TRACE(std::to_string(c.dims.x) + "x" + std::to_string(c.dims.y) + "x" + std::to_string(c.dims.z));
    PhantomParams p;
    p.dims = c.dims;
    const Volume volume = make_phantom(c.phantom, p);
    const ValueRange range = data_range(volume);
    const TransferFunction tf = range.width() > 0 ? ramp_tf(range.min, range.max) : constant_tf(kColour, 0.3);
    for (const auto& [azimuth, elevation] : {std::pair{30.0, 20.0}, std::pair{90.0, 0.0}, std::pair{0.0, 0.0}}) {
      const Camera camera = view(volume, azimuth, elevation, 32);
      const ErrorMetrics e = against_reference(volume, tf, camera, c.dims.y == 512 ? 2 : 8);
      EXPECT_LE(e.rmse, 5e-3) << "az " << azimuth;
      EXPECT_LE(e.max_abs, 0.05) << "az " << azimuth;
    }
  }
  // The 1x1x1 box is homogeneous: the exact chord opacity, once the planes
  // are fine enough for chords of a fraction of a voxel (at 2 per voxel a
  // chord of 0.3 meets one plane or none: RMSE 0.017).
  const Volume one = make_constant_box({.dims = glm::ivec3(1), .spacing = glm::dvec3(1.0)});
  const Camera camera = view(one, 30, 20, 32);
  RenderParams fine;
  fine.sample_distance = 1.0 / 64;
  const Image image = test::render_slice3d(one, constant_tf(kColour, 0.3), camera, fine);
  EXPECT_LE(compare_images(image, exact_box(one, camera, kColour, 0.3, 1.0)).rmse, 1e-3);
}

TEST(Degenerate, SpacingRatiosOfAThousand) {
  for (const glm::dvec3 spacing : {glm::dvec3(1, 1, 1000), glm::dvec3(0.001, 1, 1), glm::dvec3(1, 0.001, 1)}) {
    SCOPED_TRACE(std::to_string(spacing.x) + "," + std::to_string(spacing.y) + "," + std::to_string(spacing.z));
    PhantomParams p;
    p.dims = {8, 8, 8};
    p.spacing = spacing;
    const Volume box = make_constant_box(p);
    // Opacity per unit distance scaled to the box's smallest side, so the picture is neither empty nor opaque.
    const double unit = 8 * std::min({spacing.x, spacing.y, spacing.z});
    TransferFunction tf = constant_tf(kColour, 0.1);
    tf.opacity_unit_distance = unit;
    for (const auto& [azimuth, elevation] : {std::pair{30.0, 20.0}, std::pair{0.0, 0.0}, std::pair{90.0, 0.0}}) {
      const Camera camera = view(box, azimuth, elevation, 24);
      FrameStats stats;
      const Image image = test::render_slice3d(box, tf, camera, {}, &stats);
      EXPECT_FALSE(has_non_finite(image));
      EXPECT_GT(stats.slices, 0);
      // Measured: RMSE <= 2e-4 for 1:1 views and the 1000-long box; the
      // oblique view of the 0.008-thick plates gives 0.0036 (x) and 0.0074 (y),
      // and that error does not fall with the sample distance (0.0031 at
      // d = 5e-4, 2.5e-4 and 1.25e-4 against the reference): a precision
      // limit of slice3d at this ratio, bounded here, not hidden.
      const ErrorMetrics e = compare_images(image, exact_box(box, camera, kColour, 0.1, unit));
      EXPECT_LE(e.rmse, azimuth == 30.0 && spacing.z == 1 ? 0.015 : 1e-3)
          << "az " << azimuth << ": " << stats.slices << " slices";
    }
  }
}

TEST(Degenerate, ZoomOfAThousandthAndAThousand) {
  PhantomParams p;
  p.dims = {12, 10, 8};
  p.spacing = {1.0, 1.2, 0.8};
  const Volume blob = make_gaussian_blob(p, 0.3);
  for (bool perspective : {false, true})
    for (double zoom : {1e-3, 1e3}) {
      SCOPED_TRACE(std::string(perspective ? "perspective" : "orthographic") + " zoom " + std::to_string(zoom));
      const Camera camera = view(blob, 30, 20, 24, zoom, perspective);
      const ErrorMetrics e = against_reference(blob, ramp_tf(), camera);
      EXPECT_LE(e.rmse, 2e-3);
      EXPECT_LE(e.max_abs, 0.02);
    }
  // Zoomed out a thousandfold, the box is far smaller than a pixel: at most the centre pixel sees it.
  const Image far = test::render_slice3d(blob, ramp_tf(), view(blob, 30, 20, 24, 1e-3));
  EXPECT_LE(covered_fraction(far), 1.0 / (24 * 24));
  // Zoomed in a thousandfold (orthographic), every pixel looks through the centre of the blob.
  const Image near = test::render_slice3d(blob, ramp_tf(), view(blob, 30, 20, 24, 1e3));
  EXPECT_EQ(covered_fraction(near), 1.0);
}

TEST(Degenerate, OneSliceAndEightThousandSlices) {
  PhantomParams p;
  p.dims = {16, 12, 10};
  const Volume box = make_constant_box(p);
  const TransferFunction tf = constant_tf(kColour, 0.05);
  for (const auto& [azimuth, elevation] : {std::pair{30.0, 20.0}, std::pair{0.0, 0.0}}) {
    const Camera camera = view(box, azimuth, elevation, 24);
    const Image exact = exact_box(box, camera, kColour, 0.05, 1.0);
    FrameStats one_stats, many_stats;
    RenderParams one;
    one.slices = 1;
    const Image coarse = test::render_slice3d(box, tf, camera, one, &one_stats);
    EXPECT_FALSE(has_non_finite(coarse));
    EXPECT_LE(one_stats.slices, 1);
    EXPECT_LE(max_channel(coarse), 1.0);
    // One plane or none stands for the whole box: never more opacity than the box holds.
    for (size_t i = 0; i < coarse.pixels.size(); ++i) EXPECT_LE(coarse.pixels[i].w, exact.pixels[i].w + 1e-3);
    RenderParams many;
    many.slices = 8192;
    const Image fine = test::render_slice3d(box, tf, camera, many, &many_stats);
    EXPECT_GE(many_stats.slices, 8190);
    EXPECT_LE(compare_images(fine, exact).rmse, 1e-3) << "az " << azimuth;
  }
}

TEST(Degenerate, OpacityZeroAndAlmostOne) {
  PhantomParams p;
  p.dims = {10, 8, 6};
  p.spacing = {1.0, 1.5, 0.5};
  const Volume box = make_constant_box(p);
  const Camera camera = view(box, 30, 20, 24);
  const Image empty = test::render_slice3d(box, constant_tf(kColour, 0.0), camera);
  EXPECT_FALSE(has_non_finite(empty));
  EXPECT_EQ(max_channel(empty), 0.0);
  const double almost = 1 - 1e-9;
  const Image opaque = test::render_slice3d(box, constant_tf(kColour, almost), camera);
  EXPECT_FALSE(has_non_finite(opaque));
  EXPECT_LE(max_channel(opaque), 1.0 + 1e-6);
  // Opacity clamps at 1 - 1e-6 (SPEC 2), so A rises from 0 to 1 within a
  // chord of 0.1: only silhouette pixels differ from the exact picture
  // (measured RMSE 0.013), and wherever the box is hit in depth it is opaque with its colour.
  EXPECT_LE(compare_images(opaque, exact_box(box, camera, kColour, almost, 1.0)).rmse, 0.03);
  const Image exact = exact_box(box, camera, kColour, almost, 1.0);
  for (size_t i = 0; i < exact.pixels.size(); ++i)
    if (exact.pixels[i].w > 0.999f) {
      EXPECT_NEAR(opaque.pixels[i].x, kColour.x, 2e-3);
    }
}

// The blob with its values multiplied by `scale` (f32).
Volume scaled_blob(double scale) {
  PhantomParams p;
  p.dims = {12, 10, 9};
  p.spacing = {1.0, 0.8, 1.3};
  Volume v = make_gaussian_blob(p, 0.25);
  for (size_t i = 0; i < v.voxels.size(); i += 4) {
    float f;
    std::memcpy(&f, v.voxels.data() + i, 4);
    f = float(f * scale);
    std::memcpy(v.voxels.data() + i, &f, 4);
  }
  update_stored_range(v);
  return v;
}

TEST(Degenerate, FloatDataOfTinyAndHugeRange) {
  const Volume unit = scaled_blob(1.0);
  const Camera camera = view(unit, 30, 20, 24);
  const Image unit_image = test::render_slice3d(unit, resolve_transfer_function("", unit), camera);
  EXPECT_GT(covered_fraction(unit_image), 0.1);
  for (double scale : {1e-30, 1e30}) {
    SCOPED_TRACE("range " + std::to_string(scale));
    const Volume v = scaled_blob(scale);
    EXPECT_NEAR(data_range(v).width() / scale, data_range(unit).width(), 1e-6);
    // The default preset follows the data range, so the picture is the unit blob's.
    const TransferFunction tf = resolve_transfer_function("", v);
    const Image image = test::render_slice3d(v, tf, camera);
    EXPECT_FALSE(has_non_finite(image));
    EXPECT_LE(compare_images(image, unit_image).rmse, 1e-4);
    EXPECT_LE(against_reference(v, tf, camera).rmse, 2e-3);
  }
}

TEST(Degenerate, ConstantDataRendersAsTheConstantBox) {
  PhantomParams p;
  p.dims = {9, 7, 11};
  p.spacing = {1.2, 1.0, 0.9};
  const Volume box = make_constant_box(p, 5.0f);
  EXPECT_EQ(data_range(box).width(), 0.0);
  TransferFunction tf = ramp_tf(0.0, 10.0);   // a(5) = 0.03, c(5) halfway
  tf.opacities.back().alpha = 0.06;
  tf.opacity_unit_distance = 1.0;
  const double a = opacity_at(tf, 5.0);
  const glm::dvec3 c = color_at(tf, 5.0);
  ASSERT_NEAR(a, 0.03, 1e-12);
  for (const auto& [azimuth, elevation] : {std::pair{30.0, 20.0}, std::pair{0.0, 90.0}}) {
    const Camera camera = view(box, azimuth, elevation, 24);
    const Image image = test::render_slice3d(box, tf, camera);
    EXPECT_LE(compare_images(image, exact_box(box, camera, c, a, 1.0)).rmse, 1e-3);
    EXPECT_LE(compare_images(render_reference(box, tf, camera), exact_box(box, camera, c, a, 1.0)).rmse, 1e-4);
  }
  // The default preset on zero-range data gets a unit-wide axis: a finite picture, no crash.
  const Image preset = test::render_slice3d(box, resolve_transfer_function("", box), view(box, 30, 20, 24));
  EXPECT_FALSE(has_non_finite(preset));
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

std::string floats(std::vector<float> values) {
  std::string bytes(values.size() * 4, '\0');
  std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

TEST(Degenerate, NanAndInfVoxelsAreRejected) {
  // SPEC 1: a non-finite float voxel is bad input, refused where the range is computed.
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    Volume v = make_constant_box({.dims = glm::ivec3(4), .spacing = glm::dvec3(1.0)});
    v.source = "volume-with-" + std::to_string(bad);
    std::memcpy(v.voxels.data() + 4 * 21, &bad, 4);
    try {
      update_stored_range(v);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind, ErrorKind::bad_input);
      EXPECT_NE(std::string(e.what()).find(v.source + ": "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("voxel 21"), std::string::npos) << e.what();
    }
  }
  // Through the readers: a raw file and an NRRD, each with one bad voxel.
  const std::string dir = test::scratch_dir("stress-nan");
  std::vector<float> values(64, 0.5f);
  values[5] = std::numeric_limits<float>::infinity();
  const std::string raw = dir + "/inf.raw";
  write_file(raw, floats(values));
  values[5] = 0.5f;
  values[17] = std::numeric_limits<float>::quiet_NaN();
  const std::string nrrd = dir + "/nan.nrrd";
  write_file(nrrd, "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 4 4\nendian: little\nencoding: raw\n\n" +
                       floats(values));
  auto expect_rejected = [](const std::function<void()>& read, const std::string& path, const std::string& problem) {
    try {
      read();
      ADD_FAILURE() << path << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind, ErrorKind::bad_input);
      EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
    }
  };
  expect_rejected([&] { read_raw(raw, {.dims = glm::ivec3(4), .type = VoxelType::f32}); }, raw, "voxel 5 is infinite");
  expect_rejected([&] { read_volume(nrrd); }, nrrd, "voxel 17 is NaN");
  // Through the CLI: exit code 1 and one line naming the file.
  const std::string err = dir + "/err.txt";
  const std::string command = std::string("'") + LAMINA_EXE + "' render '" + raw +
                              "' --raw-dims 4,4,4 --raw-type f32 --out '" + dir + "/x.png' 2> '" + err + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  std::ifstream in(err);
  std::stringstream stream;
  stream << in.rdbuf();
  const std::string text = stream.str();
  EXPECT_EQ(text.rfind("lamina: " + raw + ": voxel 5 is infinite", 0), 0u) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
}

}  // namespace
}  // namespace lamina
