// The framebuffer precision study of lamina bench: a homogeneous slab whose
// transmittance is known exactly, composited into RGBA8, RGBA16F and
// RGBA32F targets with 256, 1024 and 4096 slices.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "lamina/bench/bench.h"
#include "lamina/common/error.h"
#include "lamina/render/renderer.h"
#include "lamina/volume/phantoms.h"

namespace lamina::bench {

namespace {

// A 16^3 box of unit spacing seen face-on, zoomed so every pixel's ray
// crosses the full depth L = 16: with opacity a per d0 = 1 the exact picture
// is A = 1 - (1 - a)^(L / d0) in every pixel, C = c A.
constexpr int kSlab = 16;
constexpr double kAlpha = 0.1;
const glm::dvec3 kColour(1.0, 0.5, 0.25);

TransferFunction slab_tf() {
  TransferFunction tf;
  tf.name = "constant";
  tf.colors = {ColorPoint{0.0, kColour}, ColorPoint{2.0, kColour}};
  tf.opacities = {OpacityPoint{0.0, kAlpha}, OpacityPoint{2.0, kAlpha}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

}  // namespace

std::vector<PrecisionRow> run_precision_study(const std::string& backend) {
  const Volume slab = make_constant_box({.dims = glm::ivec3(kSlab), .spacing = glm::dvec3(1.0)}, 1.0f);
  // Half-height R / zoom = 13.9 / 2 < 8: the image lies inside the front face.
  const Camera camera = make_volume_camera(slab, {.zoom = 2.0, .width = 64, .height = 64});
  const double exact = 1 - std::pow(1 - kAlpha, double(kSlab) / 1.0);
  const Image expected(camera.width, camera.height, glm::vec4(glm::vec3(kColour * exact), float(exact)));
  auto context = create_offscreen_context(parse_backend(backend, "--backend"));
  auto renderer = make_renderer(RenderMode::slice3d, *context);
  renderer->set_volume(slab);
  renderer->set_transfer_function(slab_tf());
  std::vector<PrecisionRow> rows;
  for (FramebufferFormat format : {FramebufferFormat::rgba8, FramebufferFormat::rgba16f, FramebufferFormat::rgba32f})
    for (int64_t slices : {256, 1024, 4096}) {
      RenderParams params;
      params.slices = slices;
      params.framebuffer = format;
      const FrameStats stats = renderer->draw(camera, params);
      const Image image = renderer->read_image();
      PrecisionRow row;
      row.format = std::string(to_string(format));
      row.requested_slices = slices;
      row.slices = stats.slices;
      row.exact_alpha = exact;
      row.rendered_alpha = image.at(camera.width / 2, camera.height / 2).w;
      row.error = compare_images(image, expected);
      rows.push_back(row);
    }
  return rows;
}

std::string precision_markdown(const std::vector<PrecisionRow>& rows) {
  std::ostringstream s;
  s << "Slab 16 voxels deep, opacity " << kAlpha << " per unit distance 1, colour (1, 0.5, 0.25): exact alpha "
    << "1 - (1 - a)^(L/d0) in every pixel of a 64x64 image.\n\n";
  s << "| framebuffer | slices (planes drawn) | exact alpha | rendered alpha | abs error | RMSE (RGBA) | max abs |\n"
       "|---|---|---|---|---|---|---|\n";
  char line[256];
  for (const PrecisionRow& r : rows) {
    std::snprintf(line, sizeof line, "| %s | %lld (%lld) | %.6f | %.6f | %.2e | %.2e | %.2e |\n", r.format.c_str(),
                  static_cast<long long>(r.requested_slices), static_cast<long long>(r.slices), r.exact_alpha,
                  r.rendered_alpha, std::abs(r.rendered_alpha - r.exact_alpha), r.error.rmse, r.error.max_abs);
    s << line;
  }
  return s.str();
}

void write_precision_csv(const std::string& path, const std::vector<PrecisionRow>& rows) {
  std::ofstream out(path);
  out << "framebuffer,slices,planes_drawn,exact_alpha,rendered_alpha,abs_error,rmse,max_abs\n";
  char line[256];
  for (const PrecisionRow& r : rows) {
    std::snprintf(line, sizeof line, "%s,%lld,%lld,%.9g,%.9g,%.3g,%.3g,%.3g\n", r.format.c_str(),
                  static_cast<long long>(r.requested_slices), static_cast<long long>(r.slices), r.exact_alpha,
                  r.rendered_alpha, std::abs(r.rendered_alpha - r.exact_alpha), r.error.rmse, r.error.max_abs);
    out << line;
  }
  if (!out) throw_bad_input(path, "cannot write the precision table");
}

}  // namespace lamina::bench
