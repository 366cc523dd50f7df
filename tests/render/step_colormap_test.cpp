// Step colour maps (ParaView's "Step" presets, transfer/transfer_table.h's
// jumps): on a ramp seen along its constant axis every ray meets one data
// value, so every lit pixel's colour is exactly one of the preset's step
// colours, in the reference and in every GL mode that classifies a value
// (slice3d, its MIP, slice2d, splat).
// Pre-integration is left out: its
// table integrates the transfer function between two values and is
// bilinearly filtered, so it blends neighbouring steps by design.
#include <gtest/gtest.h>

#include <cstring>

#include "lamina/reference/reference.h"
#include "render/render_test_support.h"
#include "render/step_colormap.h"
#include "support/test_support.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/transfer/transfer_table.h"

namespace lamina {

// 10 per voxel.
Volume test::step_ramp_volume() {
  Volume v;
  v.dims = glm::ivec3(101, 96, 8);
  v.type = VoxelType::f32;
  v.source = "ramp";
  std::vector<float> values;
  for (int k = 0; k < v.dims.z; k++)
    for (int j = 0; j < v.dims.y; j++)
      for (int i = 0; i < v.dims.x; i++) values.push_back(10.0f * float(i));
  v.voxels.resize(values.size() * sizeof(float));
  std::memcpy(v.voxels.data(), values.data(), v.voxels.size());
  update_stored_range(v);
  return v;
}

namespace {

TransferFunction sample_preset(const std::string& name, const Volume& volume) {
  const std::vector<TransferFunction> presets =
      load_preset_collection(test::source_dir() + "/tests/data/paraview_sample_presets.json");
  return place_on_volume(select_preset(presets, name, "paraview_sample_presets.json"), volume);
}

// The largest distance of a lit pixel's colour (rgb / alpha) from the nearest step colour.
double off_step(const Image& image, const TransferFunction& tf, int* lit = nullptr) {
  double worst = 0;
  int count = 0;
  for (const glm::vec4& p : image.pixels) {
    if (p.w < 0.02f) continue;
    ++count;
    const glm::dvec3 c = glm::dvec3(p) / double(p.w);
    double nearest = INFINITY;
    for (const ColorPoint& step : tf.colors) {
      const glm::dvec3 d = glm::abs(c - step.rgb);
      nearest = std::min(nearest, std::max({d.x, d.y, d.z}));
    }
    worst = std::max(worst, nearest);
  }
  if (lit) *lit = count;
  return worst;
}

struct StepMode {
  const char* name;
  RenderMode mode;
  bool mip;
  double off_step = 1e-3;  // a lit pixel's largest distance from a step colour
  double rmse = 2e-3, max_abs = 0.02;  // against the reference
};
// splat classifies the same table (shaders/transfer_lookup.glsl) along the
// field its sheets carry, whose slope along the ray is that of the
// normalised field (shaders/splat_sheet.frag.glsl): constant where the
// volume is, so a ray's value stays on its side of a jump.
const StepMode kStepModes[] = {{"slice3d", RenderMode::slice3d, false},
                               {"slice3d MIP", RenderMode::slice3d, true},
                               {"slice2d", RenderMode::slice2d, false},
                               {"splat", RenderMode::splat, false}};

}  // namespace

// Within float rounding of a step colour, and within 2e-3 RMSE of the reference.
void test::expect_steps_stay_steps(const Volume& volume, const TransferFunction& tf) {
  const Camera camera = test::view_camera(volume, 0, 0, 96);
  Context& context = test::shared_context(Backend::egl);
  for (const StepMode& m : kStepModes) {
    RenderParams params;
    params.mip = m.mip;
    ReferenceParams rp;
    rp.mip = m.mip;
    const Image reference = render_reference(volume, tf, camera, rp);
    const Image gl = test::render_gl_mode(m.mode, context, volume, tf, camera, params);
    int lit = 0;
    const double off = off_step(gl, tf, &lit);
    const ErrorMetrics e = compare_images(gl, reference);
    std::cout << tf.name << ", " << m.name << ": " << lit << " lit pixels, farthest from a step colour " << off
              << "; against the reference RMSE " << e.rmse << ", max " << e.max_abs << "\n";
    EXPECT_GT(lit, 96 * 40) << m.name;

    EXPECT_LE(off, m.off_step) << m.name;
    EXPECT_LE(off_step(reference, tf), 1e-6) << m.name;
    EXPECT_LE(e.rmse, m.rmse) << m.name;
    EXPECT_LE(e.max_abs, m.max_abs) << m.name;
  }
}

namespace {

TEST(StepColormap, WarmStepStaysAStepInEveryMode) {
  const Volume volume = test::step_ramp_volume();
  const TransferFunction tf = sample_preset("Warm Step", volume);
  ASSERT_FALSE(transfer_jumps(tf, data_range(volume)).empty());
  test::expect_steps_stay_steps(volume, tf);
}

}  // namespace
}  // namespace lamina
