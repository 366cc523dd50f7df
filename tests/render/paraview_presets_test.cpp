// ParaView's own presets: exported at test time by ParaView itself
// (tests/data/paraview_presets.py under scripts/paraview_python.sh), every
// one loads from the exported collection and renders, and every colour map,
// rescaled to the data range as ParaView applies it, gives ParaView's own
// colours (its VTK object, not discretised) within 1e-6. Skipped with a
// message where ParaView's Python is not installed.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "render/render_test_support.h"
#include "render/step_colormap.h"
#include "support/test_support.h"
#include "lamina/transfer/transfer_function.h"

namespace lamina {
namespace {

constexpr double kLo = -1024, kHi = 3071;  // the export's range: a 12-bit CT scan in Hounsfield units

struct Export {
  std::string dir;
  std::string problem;  // why there is none
};

// One export per test process (ParaView takes seconds to start).
const Export& paraview_export() {
  static const Export result = [] {
    Export e;
    e.dir = test::scratch_dir("paraview-presets");
    const std::string log = e.dir + "/export.log";
    const std::string command = "'" + test::source_dir() + "/scripts/paraview_python.sh' '" + test::source_dir() +
                                "/tests/data/paraview_presets.py' '" + e.dir + "' " + std::to_string(kLo) + "," +
                                std::to_string(kHi) + " > '" + log + "' 2>&1";
    const int status = std::system(command.c_str());
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (code != 0) {
      std::ifstream in(log);
      std::stringstream text;
      text << in.rdbuf();
      e.problem = (code == 77 ? "" : "export failed (exit " + std::to_string(code) + "): ") + text.str();
    }
    return e;
  }();
  return result;
}

// Skips where ParaView's Python is absent (the script's exit code 77), fails where the export broke.
#define REQUIRE_PARAVIEW(e)                                                                 \
  const Export& e = paraview_export();                                                      \
  if (e.problem.find("is not installed") != std::string::npos) GTEST_SKIP() << e.problem;   \
  ASSERT_TRUE(e.problem.empty()) << e.problem

// A 20^3 i16 volume whose values run over [kLo, kHi] (a radial ramp): the
// data range the export rescaled every colour map to.
Volume ramp_volume() {
  Volume v;
  v.dims = glm::ivec3(20);
  v.type = VoxelType::i16;
  v.source = "ramp";
  std::vector<int16_t> values;
  for (int k = 0; k < 20; k++)
    for (int j = 0; j < 20; j++)
      for (int i = 0; i < 20; i++) {
        const double r = glm::length(glm::dvec3(i, j, k) - 9.5) / glm::length(glm::dvec3(9.5));
        values.push_back(int16_t(std::lround(kHi - (kHi - kLo) * r)));
      }
  values[0] = int16_t(kLo);
  values[size_t(20 * 20 * 10 + 20 * 10 + 10)] = int16_t(kHi);
  v.voxels.resize(values.size() * 2);
  std::memcpy(v.voxels.data(), values.data(), v.voxels.size());
  update_stored_range(v);
  return v;
}

// Labels 0 (outside), 1 and 2 in nested spheres, u8.
Volume label_volume() {
  Volume v;
  v.dims = glm::ivec3(20);
  v.type = VoxelType::u8;
  v.source = "labels";
  for (int k = 0; k < 20; k++)
    for (int j = 0; j < 20; j++)
      for (int i = 0; i < 20; i++) {
        const double r = glm::length(glm::dvec3(i, j, k) - 9.5);
        v.voxels.push_back(r < 5 ? 2 : r < 9 ? 1 : 0);
      }
  update_stored_range(v);
  return v;
}

std::vector<TransferFunction> exported_presets(const Export& e) {
  return load_preset_collection(e.dir + "/presets.json");
}

TEST(ParaViewPresets, ColoursMatchParaViewOnTheDataRange) {
  REQUIRE_PARAVIEW(e);
  const std::vector<TransferFunction> presets = exported_presets(e);
  std::ifstream in(e.dir + "/colors.json");
  const nlohmann::json colors = nlohmann::json::parse(in);
  const std::vector<double> xs = colors.at("x").get<std::vector<double>>();
  const Volume volume = ramp_volume();
  ASSERT_EQ(data_range(volume).min, kLo);
  ASSERT_EQ(data_range(volume).max, kHi);
  std::map<std::string, double> worst_per_space;
  std::map<std::string, int> count_per_space;
  int maps = 0;
  for (const auto& [name, expected] : colors.at("presets").items()) {
    const TransferFunction tf = place_on_volume(select_preset(presets, name, "presets.json"), volume);
    // ParaView's rescaled points, then its colours.
    const std::vector<double> points = expected.at("RGBPoints").get<std::vector<double>>();
    ASSERT_EQ(points.size(), tf.colors.size() * 4) << name;
    for (size_t i = 0; i < tf.colors.size(); i++) {
      EXPECT_NEAR(tf.colors[i].x, points[4 * i], 1e-9 * (kHi - kLo)) << name << " point " << i;
    }
    const auto rgb = expected.at("rgb").get<std::vector<std::vector<double>>>();
    double worst = 0;
    for (size_t i = 0; i < xs.size(); i++) {
      const glm::dvec3 c = color_at(tf, xs[i]);
      for (int k = 0; k < 3; k++) worst = std::max(worst, std::abs(c[k] - rgb[i][k]));
    }
    EXPECT_LE(worst, 1e-6) << name;
    const nlohmann::json saved = nlohmann::json::parse(to_json(tf))[0];
    const std::string key = saved.at("ColorSpace").get<std::string>();
    worst_per_space[key] = std::max(worst_per_space[key], worst);
    count_per_space[key]++;
    maps++;
  }
  EXPECT_EQ(maps, 128);
  for (const auto& [space, worst] : worst_per_space) {
    std::cout << space << ": " << count_per_space[space] << " colour maps, max colour difference " << worst << "\n";
  }
  // Step and CIELAB are among them.
  EXPECT_EQ(count_per_space["Step"], 10);
  EXPECT_EQ(count_per_space["CIELAB"], 1);
}

TEST(ParaViewPresets, EveryPresetLoadsAndRenders) {
  REQUIRE_PARAVIEW(e);
  const std::vector<TransferFunction> presets = exported_presets(e);
  ASSERT_EQ(presets.size(), 195u);
  Context& context = test::shared_context(Backend::egl);
  const Volume ramp = ramp_volume(), labels = label_volume();
  auto ramp_renderer = make_renderer(RenderMode::slice3d, context);
  ramp_renderer->set_volume(ramp);
  auto label_renderer = make_renderer(RenderMode::slice3d, context);
  label_renderer->set_volume(labels);
  RenderParams params;
  params.slices = 24;
  int categorical = 0;
  for (const TransferFunction& preset : presets) {
    const bool is_label = preset.categorical;
    categorical += is_label;
    const Volume& volume = is_label ? labels : ramp;
    VolumeRenderer& renderer = is_label ? *label_renderer : *ramp_renderer;
    const TransferFunction tf = place_on_volume(preset, volume);
    renderer.set_transfer_function(tf);
    renderer.draw(test::view_camera(volume, 30, 20, 24), params);
    const Image image = renderer.read_image();
    EXPECT_FALSE(has_non_finite(image)) << preset.name;
    EXPECT_GT(covered_fraction(image), 0.15) << preset.name;
  }
  EXPECT_EQ(categorical, 67);
}

// ParaView's own Step colour maps (KAAMS Step among them) stay steps in every mode.
TEST(ParaViewPresets, StepColourMapsStayStepsInEveryMode) {
  REQUIRE_PARAVIEW(e);
  const std::vector<TransferFunction> presets = exported_presets(e);
  const Volume volume = test::step_ramp_volume();
  int steps = 0;
  bool kaams = false;
  for (const TransferFunction& preset : presets) {
    if (preset.categorical || preset.color_space != ColorSpace::step) continue;
    ++steps;
    kaams |= preset.name == "KAAMS Step";
    SCOPED_TRACE(preset.name);
    test::expect_steps_stay_steps(volume, place_on_volume(preset, volume));
  }
  EXPECT_EQ(steps, 10);
  EXPECT_TRUE(kaams);
}

}  // namespace
}  // namespace lamina
