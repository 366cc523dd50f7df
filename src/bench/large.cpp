// lamina bench --large: the large-volume cases (bench.h).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "bench/bench.h"
#include "common/error.h"
#include "common/parallel.h"
#include "common/quote.h"
#include "gl/context.h"
#include "render/slice3d.h"

namespace lamina::bench {
namespace {

// A spherical shell and an off-centre blob, in [0, 1], smooth (quartic
// falloffs, cheap to generate a billion of): structure at every scale the
// skipping bricks and pages see, and empty space around it.
float synthetic_value(const glm::dvec3& p) {
  auto bump = [](double x) { return x < 1 ? (1 - x) * (1 - x) : 0.0; };
  const double r = glm::length(p - 0.5);
  const glm::dvec3 q = p - glm::dvec3(0.62, 0.45, 0.4);
  return float(std::min(1.0, bump(std::pow((r - 0.36) / 0.05, 2.0)) + bump(glm::dot(q, q) / 0.01)));
}

TransferFunction large_tf(const Volume& v) {
  const double top = v.type == VoxelType::u8 ? 255.0 : 1.0;
  TransferFunction tf;
  tf.name = "large";
  tf.colors = {ColorPoint{0, {0.2, 0.3, 0.9}}, ColorPoint{0.5 * top, {0.9, 0.6, 0.2}}, ColorPoint{top, {1.0, 1.0, 0.9}}};
  tf.opacities = {OpacityPoint{0, 0.0}, OpacityPoint{0.3 * top, 0.0}, OpacityPoint{0.7 * top, 0.1},
                  OpacityPoint{top, 0.3}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

std::string fixed(double x, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, x);
  return buffer;
}

}  // namespace

const std::vector<LargeCase>& large_cases() {
  static const std::vector<LargeCase> cases = {
      {"2304x2304x64-u8", {2304, 2304, 64}, VoxelType::u8},
      {"1024^3-u8", {1024, 1024, 1024}, VoxelType::u8},
      {"768^3-f32", {768, 768, 768}, VoxelType::f32},
      {"2048^3-u8", {2048, 2048, 2048}, VoxelType::u8, 2048},
  };
  return cases;
}

const LargeCase& find_large_case(const std::string& name) {
  for (const LargeCase& c : large_cases())
    if (c.name == name) return c;
  throw_usage("--cases", "unknown case " + quote(name));
}

Volume synthetic_volume(const LargeCase& c) {
  Volume v;
  v.dims = c.dims;
  v.type = c.type;
  v.source = "synthetic:" + c.name;
  check_geometry(v.source, glm::i64vec3(c.dims), v.spacing, c.type, uint64_t(1) << 40);
  v.voxels.resize(size_t(v.voxel_count()) * voxel_size(c.type));
  const glm::dvec3 inv = 1.0 / glm::dvec3(c.dims);
  parallel_for(0, c.dims.z, [&](int64_t k) {
    for (int j = 0; j < c.dims.y; ++j)
      for (int i = 0; i < c.dims.x; ++i) {
        const float f = synthetic_value((glm::dvec3(i, j, double(k)) + 0.5) * inv);
        const size_t index = v.index(i, j, k);
        if (c.type == VoxelType::u8) {
          v.voxels[index] = uint8_t(std::lround(f * 255.0f));
        } else {
          std::memcpy(&v.voxels[index * 4], &f, 4);
        }
      }
  });
  update_stored_range(v);
  return v;
}

std::string run_large_case(const LargeCase& c, const LargeRunParams& run) {
  const bool shading = run.shading;
  const int frames = run.frames, gpu_memory_mb = run.gpu_memory_mb;
  const auto start = std::chrono::steady_clock::now();
  auto volume = std::make_shared<const Volume>(synthetic_volume(c));
  const double generated_s = seconds_since(start);
  auto context = create_offscreen_context(std::nullopt);
  const auto open = std::chrono::steady_clock::now();
  Slice3dRenderer renderer(*context);
  renderer.share_volume(volume);
  renderer.set_transfer_function(large_tf(*volume));
  CameraParams cp;
  cp.azimuth = 30;
  cp.elevation = 20;
  cp.width = cp.height = 512;
  const Camera camera = make_volume_camera(*volume, cp);
  RenderParams params;
  params.shading = shading;
  params.sample_distance = 1.0;  // 1 sample per voxel (spacing 1)
  params.texture_budget_mb = gpu_memory_mb > 0 ? gpu_memory_mb : c.gpu_memory_mb;
  FrameStats first = renderer.draw(camera, params);
  context->finish();
  const double first_image_s = seconds_since(open);
  std::vector<double> ms;
  FrameStats last;
  for (int f = 0; f < frames; ++f) {
    const auto t = std::chrono::steady_clock::now();
    last = renderer.draw(camera, params);
    context->finish();
    ms.push_back(1000.0 * seconds_since(t));
  }
  std::sort(ms.begin(), ms.end());
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const nlohmann::json j = {{"case", c.name},
                            {"shading", shading},
                            {"generated_s", generated_s},
                            {"first_image_s", first_image_s},
                            {"median_frame_ms", ms.empty() ? 0.0 : ms[ms.size() / 2]},
                            {"peak_rss_mib", double(usage.ru_maxrss) / 1024.0},
                            {"volume_mib", double(volume->voxels.size()) / double(1 << 20)},
                            {"texture_mib", double(last.texture_bytes) / double(1 << 20)},
                            {"paged", renderer.paged()},
                            {"pages_resident", last.pages_resident},
                            {"pages_uploaded_first", first.pages_uploaded},
                            {"pages_uploaded_per_frame", last.pages_uploaded},
                            {"page_runs", last.page_runs},
                            {"bricks_drawn", last.bricks_drawn},
                            {"bricks_total", last.bricks_total}};
  return j.dump();
}


std::string large_table_header() {
  return "| volume | shading | first image s | median frame ms | peak RSS MiB | volume MiB | texture MiB | "
         "pages resident | uploaded first / per frame | runs |\n|---|---|---|---|---|---|---|---|---|---|\n";
}

std::string large_table_row(const std::string& name, bool shading, const std::string& json, int exit_code) {
  const std::string head = "| " + name + " | " + (shading ? "yes" : "no") + " | ";
  if (json.empty()) return head + "failed (exit " + std::to_string(exit_code) + ") | | | | | | | |\n";
  const nlohmann::json j = nlohmann::json::parse(json);
  return head + fixed(j["first_image_s"], 1) + " | " + fixed(j["median_frame_ms"], 0) + " | " +
         fixed(j["peak_rss_mib"], 0) + " | " + fixed(j["volume_mib"], 0) + " | " + fixed(j["texture_mib"], 0) + " | " +
         (j["paged"].get<bool>() ? std::to_string(j["pages_resident"].get<int64_t>()) : std::string("one texture")) +
         " | " + std::to_string(j["pages_uploaded_first"].get<int64_t>()) + " / " +
         std::to_string(j["pages_uploaded_per_frame"].get<int64_t>()) + " | " +
         std::to_string(j["page_runs"].get<int64_t>()) + " |\n";
}

}  // namespace lamina::bench
