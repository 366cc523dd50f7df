// lamina bench --large: synthetic volumes of 100 MB to 8 GiB, generated in
// memory (never stored), rendered by slice3d at 512x512, 1 sample per voxel,
// with and without shading. Each case runs in its own process (this
// executable again, with --run), so each peak RSS is that case's alone.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/commands.h"
#include "common/error.h"
#include "common/quote.h"
#include "common/parallel.h"
#include "gl/context.h"
#include "render/slice3d.h"
#include "transfer/transfer_function.h"
#include "volume/volume.h"

namespace lamina::cli {

namespace {

struct LargeCase {
  std::string name;
  glm::ivec3 dims;
  VoxelType type;
  int gpu_memory_mb = 0;  // 0: the default budget
};

const std::vector<LargeCase>& large_cases() {
  static const std::vector<LargeCase> cases = {
      {"2304x2304x64-u8", {2304, 2304, 64}, VoxelType::u8},
      {"1024^3-u8", {1024, 1024, 1024}, VoxelType::u8},
      {"768^3-f32", {768, 768, 768}, VoxelType::f32},
      {"2048^3-u8", {2048, 2048, 2048}, VoxelType::u8, 2048},
  };
  return cases;
}

// A spherical shell and an off-centre blob, in [0, 1], smooth (quartic
// falloffs, cheap to generate a billion of): structure at every scale the
// skipping bricks and pages see, and empty space around it.
float synthetic_value(const glm::dvec3& p) {
  auto bump = [](double x) { return x < 1 ? (1 - x) * (1 - x) : 0.0; };
  const double r = glm::length(p - 0.5);
  const glm::dvec3 q = p - glm::dvec3(0.62, 0.45, 0.4);
  return float(std::min(1.0, bump(std::pow((r - 0.36) / 0.05, 2.0)) + bump(glm::dot(q, q) / 0.01)));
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

// One case in this process: one JSON line on stdout.
int run_case(const LargeCase& c, bool shading, int frames, int gpu_memory_mb) {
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
  std::cout << j.dump() << std::endl;
  return 0;
}

std::string fixed(double x, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, x);
  return buffer;
}

}  // namespace

int bench_large_command(const std::vector<std::string>& args) {
  std::string cases = "2304x2304x64-u8,1024^3-u8,768^3-f32", run;
  int frames = 3, gpu_memory_mb = 0;
  bool shading = false, large = true;
  FlagParser p("lamina bench --large");
  p.flag("large", &large, "the large-volume benchmark");
  p.option("cases", &cases,
           "comma-separated: 2304x2304x64-u8, 1024^3-u8, 768^3-f32, 2048^3-u8 (default: all but 2048^3-u8, "
           "which takes 8 GiB of RAM and the gpu budget 2048 MB)");
  p.option("frames", &frames, "timed frames after the first (default 3)");
  p.option("gpu-memory", &gpu_memory_mb, "texture budget in MB for every case (default: each case's)");
  p.option("run", &run, "run one case in this process (what the sweep starts)");
  p.flag("shading", &shading, "with --run: shaded");
  if (!p.parse(args)) return 0;
  if (frames < 1) throw_usage("--frames", "must be >= 1");
  auto find = [](const std::string& name) -> const LargeCase& {
    for (const LargeCase& c : large_cases())
      if (c.name == name) return c;
    throw_usage("--cases", "unknown case " + quote(name));
  };
  if (!run.empty()) return run_case(find(run), shading, frames, gpu_memory_mb);

  std::cout << "| volume | shading | first image s | median frame ms | peak RSS MiB | volume MiB | texture MiB | "
               "pages resident | uploaded first / per frame | runs |\n|---|---|---|---|---|---|---|---|---|---|\n";
  // This executable, by its path: a shell started by popen would read its own /proc/self/exe.
  char self[4096] = {0};
  const ssize_t self_length = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (self_length <= 0) throw_gl("bench --large", "cannot find this executable (/proc/self/exe)");
  std::string list = cases;
  for (size_t at = 0; at <= list.size();) {
    const size_t comma = std::min(list.find(',', at), list.size());
    const std::string name = list.substr(at, comma - at);
    at = comma + 1;
    if (name.empty()) continue;
    find(name);
    for (bool shaded : {false, true}) {
      std::string command = "'" + std::string(self) + "' bench --large --run '" + name + "' --frames " + std::to_string(frames);
      if (shaded) command += " --shading";
      if (gpu_memory_mb > 0) command += " --gpu-memory " + std::to_string(gpu_memory_mb);
      FILE* child = popen(command.c_str(), "r");
      if (!child) throw_gl("bench --large", "cannot start " + quote(command));
      std::string out;
      char buffer[4096];
      while (size_t n = fread(buffer, 1, sizeof(buffer), child)) out.append(buffer, n);
      const int status = pclose(child);
      const auto line = out.rfind('{');
      if (status != 0 || line == std::string::npos) {
        std::cout << "| " << name << " | " << (shaded ? "yes" : "no") << " | failed (exit " << WEXITSTATUS(status)
                  << ") | | | | | | | |\n" << std::flush;
        continue;
      }
      const nlohmann::json j = nlohmann::json::parse(out.substr(line));
      std::cout << "| " << name << " | " << (shaded ? "yes" : "no") << " | " << fixed(j["first_image_s"], 1) << " | "
                << fixed(j["median_frame_ms"], 0) << " | " << fixed(j["peak_rss_mib"], 0) << " | "
                << fixed(j["volume_mib"], 0) << " | " << fixed(j["texture_mib"], 0) << " | "
                << (j["paged"].get<bool>() ? std::to_string(j["pages_resident"].get<int64_t>()) : std::string("one texture"))
                << " | " << j["pages_uploaded_first"].get<int64_t>() << " / "
                << j["pages_uploaded_per_frame"].get<int64_t>() << " | " << j["page_runs"].get<int64_t>() << " |\n"
                << std::flush;
    }
  }
  return 0;
}

}  // namespace lamina::cli
