// The VTK peers of lamina bench: vtkGPUVolumeRayCastMapper and
// vtkFixedPointVolumeRayCastMapper through benchmarks/peers/vtk_peer.py, on
// the same volume, transfer function, camera (--spec-camera) and voxel
// convention (--cell-centred), measured against lamina's reference.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "lamina/bench/bench.h"
#include "lamina/common/error.h"

extern char** environ;

namespace lamina::bench {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPython = "/usr/bin/python3";   // Debian's, the one that sees python3-vtk9
constexpr const char* kXvfb = "/usr/bin/Xvfb";

std::string x_socket(const std::string& number) { return "/tmp/.X11-unix/X" + number; }

// The X socket of a display name ":N" or ":N.S"; empty for anything else (TCP displays).
std::string display_socket(const std::string& display) {
  if (display.size() < 2 || display[0] != ':') return "";
  return x_socket(display.substr(1, display.find('.') - 1));
}

bool display_reachable(const char* display) {
  if (!display || !*display) return false;
  const std::string socket = display_socket(display);
  return socket.empty() || fs::exists(socket);
}

// What the peer reads: headerless raw uint8, or uint16 after shifting the
// stored values to start at 0.
struct PeerVolume {
  std::string dtype;
  double shift = 0;   // peer value = stored + shift
};

std::optional<PeerVolume> peer_volume_type(const Volume& v) {
  if (v.type == VoxelType::u8) return PeerVolume{"uint8", 0};
  if (v.type == VoxelType::f32) return std::nullopt;
  const double shift = v.stored_range.min < 0 ? -v.stored_range.min : 0;
  if (v.stored_range.max + shift > 65535) return std::nullopt;
  return PeerVolume{"uint16", shift};
}

void write_peer_volume(const std::string& path, const Volume& v, const PeerVolume& pv) {
  std::ofstream out(path, std::ios::binary);
  if (pv.dtype == "uint8") {
    out.write(reinterpret_cast<const char*>(v.voxels.data()), std::streamsize(v.voxels.size()));
  } else {
    std::vector<uint16_t> values(size_t(v.voxel_count()));
    size_t n = 0;
    for (int64_t k = 0; k < v.dims.z; ++k)
      for (int64_t j = 0; j < v.dims.y; ++j)
        for (int64_t i = 0; i < v.dims.x; ++i) values[n++] = uint16_t(std::lround(stored_value(v, i, j, k) + pv.shift));
    out.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * 2));
  }
  if (!out) throw_bad_input(path, "cannot write the peer's volume");
}

// The transfer function as the peer's {"points": [[value, r, g, b, a], ...]}
// in its (stored, shifted) values: every control point plus 1024 samples
// across the data range, so colour spaces other than RGB and opacity
// midpoints survive VTK's piecewise-linear interpolation.
void write_peer_tf(const std::string& path, const Volume& v, const TransferFunction& tf, const PeerVolume& pv) {
  const ValueRange data = data_range(v), defined = defined_range(tf);
  std::set<double> xs;
  for (const ColorPoint& c : tf.colors) xs.insert(c.x);
  for (const OpacityPoint& o : tf.opacities) xs.insert(o.x);
  const double lo = std::min(data.min, defined.min), hi = std::max(data.max, defined.max);
  const int samples = 1024;
  for (int i = 0; i <= samples; ++i) xs.insert(lo + (hi - lo) * i / samples);
  std::vector<nlohmann::json> points;
  for (double x : xs) {
    const double peer_value = (x - v.rescale_intercept) / v.rescale_slope + pv.shift;
    const glm::dvec3 c = color_at(tf, x);
    points.push_back({peer_value, c.x, c.y, c.z, opacity_at(tf, x)});
  }
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
  std::ofstream out(path);
  out << nlohmann::json{{"points", points}}.dump() << "\n";
  if (!out) throw_bad_input(path, "cannot write the peer's transfer function");
}

// A field of the peer's JSON line, or `fallback` where it is absent or null.
template <class T>
T field(const nlohmann::json& j, const char* key, T fallback) {
  const auto it = j.find(key);
  return it != j.end() && !it->is_null() ? it->get<T>() : fallback;
}

std::string last_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

std::optional<nlohmann::json> json_result(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::optional<nlohmann::json> result;
  while (std::getline(in, line))
    if (!line.empty() && line[0] == '{') result = nlohmann::json::parse(line, nullptr, false);
  if (result && result->is_discarded()) return std::nullopt;
  return result;
}

}  // namespace

std::string shell_quote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::optional<std::string> peers_unavailable(const BenchParams& params) {
  if (!fs::exists(params.peer_script)) return params.peer_script + " not found";
  if (std::system((std::string(kPython) + " -c 'import vtk' > /dev/null 2>&1").c_str()) != 0)
    return std::string(kPython) + " cannot import vtk (apt-get install python3-vtk9 python3-numpy)";
  if (!display_reachable(std::getenv("DISPLAY")) && !fs::exists(kXvfb))
    return "no X server is reachable and Xvfb is not installed (apt-get install xvfb)";
  return std::nullopt;
}

PeerDisplay::PeerDisplay() {
  if (const char* current = std::getenv("DISPLAY"); display_reachable(current)) {
    display_ = current;
    return;
  }
  int number = 90;
  auto taken = [](const std::string& n) { return fs::exists(x_socket(n)) || fs::exists("/tmp/.X" + n + "-lock"); };
  while (number < 200 && taken(std::to_string(number))) ++number;
  display_ = std::string(":").append(std::to_string(number));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  std::vector<std::string> words = {kXvfb, display_, "-screen", "0", "1280x1024x24", "-nolisten", "tcp"};
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int failed = posix_spawn(&pid, kXvfb, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (failed) throw_bad_input(kXvfb, std::string("cannot start: ") + std::strerror(failed));
  server_pid_ = pid;
  // Xvfb is ready when its socket appears; give up after 10 s.
  for (int tries = 0; tries < 100; ++tries) {
    if (fs::exists(display_socket(display_))) return;
    int status = 0;
    if (waitpid(server_pid_, &status, WNOHANG) == server_pid_) {
      server_pid_ = 0;
      throw_bad_input(kXvfb, "exited before display " + display_ + " was ready");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  kill(server_pid_, SIGTERM);
  waitpid(server_pid_, nullptr, 0);
  server_pid_ = 0;
  throw_bad_input(kXvfb, "display " + display_ + " did not come up within 10 s");
}

PeerDisplay::~PeerDisplay() {
  if (server_pid_ > 0) {
    kill(server_pid_, SIGTERM);
    waitpid(server_pid_, nullptr, 0);
  }
}

void run_peers(const BenchParams& params, const BenchDataset& d, const BenchView& view, const Image& reference,
               const PeerDisplay& display, std::vector<BenchPoint>& points, std::vector<BenchSkip>& skips) {
  const Volume& v = d.volume;
  const std::optional<PeerVolume> pv = peer_volume_type(v);
  if (!pv) {
    skips.push_back({"VTK peers on " + d.name, "vtk_peer.py reads only uint8 or uint16 raw volumes"});
    std::cerr << "lamina bench: skipping the VTK peers on " << d.name << ": it reads only uint8 or uint16 volumes\n";
    return;
  }
  const fs::path dir = fs::path(params.out) / "peers";
  fs::create_directories(dir);
  const std::string raw = (dir / (d.name + ".raw")).string();
  const size_t raw_bytes = size_t(v.voxel_count()) * (pv->dtype == "uint8" ? 1 : 2);
  if (!fs::exists(raw) || fs::file_size(raw) != raw_bytes) write_peer_volume(raw, v, *pv);
  const std::string tf_path = (dir / (d.name + "-" + d.tf.name + ".json")).string();
  write_peer_tf(tf_path, v, d.tf, *pv);

  const double smallest_spacing = std::min({v.spacing.x, v.spacing.y, v.spacing.z});
  const double unit_distance = opacity_unit_distance(d.tf, v);
  for (const char* mapper : {"gpu", "fixedpoint"}) {
    for (double spv : params.peer_densities) {
      const double step = smallest_spacing / spv;
      char tag[160];
      std::snprintf(tag, sizeof tag, "%s-%s-%s-spv%g", d.name.c_str(), view_label(view).c_str(), mapper, spv);
      const std::string stem = (dir / tag).string();
      char numbers[512];
      std::snprintf(numbers, sizeof numbers,
                    " --dims %d %d %d --spacing %.17g %.17g %.17g --size %d %d --azimuth %.17g --elevation %.17g"
                    " --zoom 1 --sample-distance %.17g --opacity-unit-distance %.17g --frames %d --warmup 1"
                    " --background %.17g %.17g %.17g",
                    v.dims.x, v.dims.y, v.dims.z, v.spacing.x, v.spacing.y, v.spacing.z, params.width, params.height,
                    view.azimuth, view.elevation, step, unit_distance, params.frames, params.background.x,
                    params.background.y, params.background.z);
      const std::string command = "DISPLAY=" + display.display() + " " + kPython + " " +
                                  shell_quote(params.peer_script) + " --volume " + shell_quote(raw) + " --dtype " +
                                  pv->dtype + " --tf " + shell_quote(tf_path) + " --spec-camera --cell-centred" +
                                  " --mapper " + mapper + numbers + " --out " + shell_quote(stem + ".png") + " > " +
                                  shell_quote(stem + ".json") + " 2> " + shell_quote(stem + ".log");
      const int status = std::system(command.c_str());
      const std::optional<nlohmann::json> result = json_result(stem + ".json");
      if (status != 0 || !result || !fs::exists(stem + ".png")) {
        const std::string why = "vtk_peer.py failed: " + last_line(stem + ".log");
        skips.push_back({std::string("vtk-") + mapper + " on " + d.name, why});
        std::cerr << "lamina bench: skipping vtk-" << mapper << " on " << d.name << ": " << why << "\n";
        break;
      }
      const Image picture = read_png(stem + ".png");
      if (picture.width != reference.width || picture.height != reference.height) {
        skips.push_back({std::string("vtk-") + mapper + " on " + d.name, "its PNG has another size"});
        break;
      }
      BenchPoint p;
      p.mode = std::string("vtk-") + mapper;
      p.dataset = d.name;
      p.view = view;
      p.width = params.width;
      p.height = params.height;
      p.samples_per_voxel = spv;
      p.sample_distance = step;
      p.frames = params.frames;
      p.ms = {field(*result, "median_ms", 0.0), field(*result, "min_ms", 0.0), field(*result, "max_ms", 0.0)};
      // The PNG has the background in it already: compare RGB over the same background.
      p.displayed =
          compare_images(picture, with_background(reference, glm::vec3(params.background)), {.include_alpha = false});
      p.backend = "vtk " + field(*result, "vtk", std::string("?"));
      p.gl_renderer = mapper == std::string("gpu")
                          ? field(*result, "gl_renderer", std::string("?"))
                          : "CPU (" + std::to_string(field(*result, "fixedpoint_threads", 0)) + " threads)";
      std::printf("%-22s %-9s %-10s spv %-5g d %-8.4g              %9.2f ms  displayed RMSE %.5f  max %.4f\n",
                  p.mode.c_str(), p.dataset.c_str(), view_label(view).c_str(), spv, step, p.ms.median,
                  p.displayed.rmse, p.displayed.max_abs);
      std::fflush(stdout);
      points.push_back(p);
    }
  }
}

}  // namespace lamina::bench
