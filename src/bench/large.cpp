// lamina bench --large: the large-volume cases (bench.h).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "lamina/bench/bench.h"
#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/common/quote.h"
#include "lamina/gl/context.h"
#include "lamina/render/slice3d/renderer.h"
#include "lamina/paging/budget.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/zarr_writer.h"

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

// Bytes of a file, or of every file under a folder (an OME-Zarr).
uint64_t path_bytes(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_directory(path, ec)) return std::filesystem::file_size(path, ec);
  uint64_t total = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(path, ec))
    if (entry.is_regular_file(ec)) total += entry.file_size(ec);
  return total;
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
      {"2048^3-u8", {2048, 2048, 2048}, VoxelType::u8, 2048, 4096},
      {"1024^3-u8-gzip", {1024, 1024, 1024}, VoxelType::u8, 0, 0, true},
      {"1024^3-u8-zarr", {1024, 1024, 1024}, VoxelType::u8, 0, 0, false, true},
      {"1024^3-u8-zarr-paged", {1024, 1024, 1024}, VoxelType::u8, 384, 1024, false, true},
  };
  return cases;
}

const LargeCase& find_large_case(const std::string& name) {
  for (const LargeCase& c : large_cases())
    if (c.name == name) return c;
  throw_usage("--cases", "unknown case " + quote(name));
}

namespace {

// Row (j, k) of synthetic_volume, stored as the case's type: synthetic_value
// evaluated only where the shell or the blob can reach (elsewhere it is
// exactly 0), which makes billions of voxels cheap to generate.
void synthetic_row(const LargeCase& c, int j, int k, uint8_t* out) {
  const glm::dvec3 inv = 1.0 / glm::dvec3(c.dims);
  const double y = (j + 0.5) * inv.y, z = (k + 0.5) * inv.z;
  std::memset(out, 0, size_t(c.dims.x) * voxel_size(c.type));
  // The voxels x where (x - cx)^2 < reach^2 - rest, widened by a voxel.
  const auto span = [&](double cx, double reach, double rest, int& lo, int& hi) {
    const double room = reach * reach - rest;
    lo = 1, hi = 0;
    if (room <= 0) return;
    const double w = std::sqrt(room);
    lo = std::max(0, int(std::floor((cx - w) * c.dims.x - 0.5)) - 1);
    hi = std::min(c.dims.x - 1, int(std::ceil((cx + w) * c.dims.x - 0.5)) + 1);
  };
  int lo[2], hi[2];
  span(0.5, 0.41, (y - 0.5) * (y - 0.5) + (z - 0.5) * (z - 0.5), lo[0], hi[0]);
  span(0.62, 0.1, (y - 0.45) * (y - 0.45) + (z - 0.4) * (z - 0.4), lo[1], hi[1]);
  for (int s = 0; s < 2; ++s)
    for (int i = lo[s]; i <= hi[s]; ++i) {
      const float f = synthetic_value(glm::dvec3((i + 0.5) * inv.x, y, z));
      if (c.type == VoxelType::u8) {
        out[i] = uint8_t(std::lround(f * 255.0f));
      } else {
        std::memcpy(out + size_t(i) * 4, &f, 4);
      }
    }
}

}  // namespace

TemporaryPath::~TemporaryPath() {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

std::unique_ptr<TemporaryPath> write_synthetic_file(const LargeCase& c) {
  if (c.zarr) {
    LargeCase raw = c;
    raw.zarr = false;
    const auto nrrd = write_synthetic_file(raw);
    auto zarr = std::make_unique<TemporaryPath>(nrrd->path.substr(0, nrrd->path.size() - 5) + ".zarr");
    ReadParams read;
    read.memory_mb = 1024;
    ConvertParams convert;
    convert.memory_mb = 1024;
    convert_to_ome_zarr(nrrd->path, std::nullopt, read, zarr->path, convert);
    return zarr;
  }
  std::error_code ec;
  const std::filesystem::path folder = std::filesystem::temp_directory_path(ec);
  std::string name = "lamina-large-" + std::to_string(getpid()) + "-" + c.name + ".nrrd";
  std::replace(name.begin(), name.end(), '^', '_');
  auto file = std::make_unique<TemporaryPath>(((ec ? std::filesystem::path("/tmp") : folder) / name).string());
  const std::string header = "NRRD0004\n# lamina bench --large synthetic volume\ntype: " +
                             std::string(c.type == VoxelType::u8 ? "uint8" : "float") + "\ndimension: 3\nsizes: " +
                             std::to_string(c.dims.x) + " " + std::to_string(c.dims.y) + " " +
                             std::to_string(c.dims.z) + "\nendian: little\nencoding: " + (c.gzip ? "gzip" : "raw") +
                             "\n\n";
  std::FILE* out = std::fopen(file->path.c_str(), "wb");
  if (!out) throw_gl("bench --large", "cannot create " + quote(file->path));
  bool ok = std::fwrite(header.data(), 1, header.size(), out) == header.size() && std::fflush(out) == 0;
  // The gzip stream continues the same file after the header.
  gzFile gz = c.gzip ? gzdopen(dup(fileno(out)), "ab1") : nullptr;
  ok = ok && (gz || !c.gzip);
  const size_t row = size_t(c.dims.x) * voxel_size(c.type);
  std::vector<uint8_t> slice(row * size_t(c.dims.y));
  for (int k = 0; k < c.dims.z && ok; ++k) {
    parallel_for(0, c.dims.y, [&](int64_t j) { synthetic_row(c, int(j), k, slice.data() + size_t(j) * row); });
    ok = gz ? gzwrite(gz, slice.data(), unsigned(slice.size())) == int(slice.size())
            : std::fwrite(slice.data(), 1, slice.size(), out) == slice.size();
  }
  if (gz) ok = gzclose(gz) == Z_OK && ok;
  ok = std::fclose(out) == 0 && ok;
  if (!ok) throw_gl("bench --large", "cannot write " + quote(file->path) + " (is the disk full?)");
  return file;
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
  const int memory_mb = run.memory_mb > 0 ? run.memory_mb : c.memory_mb;
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<TemporaryPath> written;
  if (run.file.empty()) written = write_synthetic_file(c);
  const std::string path = run.file.empty() ? written->path : run.file;
  const double generated_s = seconds_since(start);
  ReadParams read;
  read.memory_mb = memory_mb;
  const int texture_mb = gpu_memory_mb > 0 ? gpu_memory_mb : c.gpu_memory_mb;
  // As `lamina render` reads a chunked file: from its chunks where it pages.
  read.chunked_reading = ReadParams::ChunkedReading::when_large;
  read.chunked_page_bytes = uint64_t(texture_budget_bytes(
      {.requested_mb = texture_mb, .physical_bytes = physical_memory_bytes(), .host_memory_mb = memory_mb}));
  // A fresh cache, so the first open decodes and the second maps what it wrote.
  const TemporaryPath cache(path + "." + std::to_string(getpid()) + ".cache");
  read.cache_dir = cache.path;
  auto opened = std::chrono::steady_clock::now();
  std::shared_ptr<const Volume> volume = std::make_shared<const Volume>(read_volume(path, std::nullopt, read));
  const double open_first_s = seconds_since(opened);
  volume.reset();
  opened = std::chrono::steady_clock::now();
  volume = std::make_shared<const Volume>(read_volume(path, std::nullopt, read));
  const double open_second_s = seconds_since(opened);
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
  params.texture_budget_mb = texture_mb;
  params.host_memory_mb = memory_mb;
  const int64_t gl_kb = gl_free_texture_memory_kb();
  check_host_memory(host_memory_needs(
      RenderMode::slice3d, *volume, params, gl_kb == 0,
      texture_budget_bytes({params.texture_budget_mb, gl_kb, physical_memory_bytes(), memory_mb})));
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
  const ChunkStats chunks = volume->chunks ? volume->chunks->stats() : ChunkStats{};
  const std::string read_as = volume->chunks ? "chunks"
                              : volume->voxels.mapping() ? (c.gzip ? "cache (mapped)" : "mapped")
                                                         : "in memory";
  const nlohmann::json j = {{"case", c.name},
                            {"read_as", read_as},
                            {"file_mib", double(path_bytes(path)) / double(1 << 20)},
                            {"chunks_decoded", chunks.chunks_decoded},
                            {"peak_decoded_mib", double(chunks.peak_decoded_bytes) / double(1 << 20)},
                            {"shading", shading},
                            {"generated_s", generated_s},
                            {"open_first_s", open_first_s},
                            {"open_second_s", open_second_s},
                            {"mapped", volume->voxels.mapping() != nullptr},
                            {"memory_mb", memory_mb},
                            {"first_image_s", first_image_s},
                            {"median_frame_ms", ms.empty() ? 0.0 : ms[ms.size() / 2]},
                            {"peak_rss_mib", double(usage.ru_maxrss) / 1024.0},
                            {"volume_mib", double(volume->voxel_count() * int64_t(voxel_size(volume->type))) / double(1 << 20)},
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
  return "| volume | shading | read as | file MiB | open s, first / second | first image s | median frame ms | peak RSS MiB | "
         "volume MiB | texture MiB | pages resident | uploaded first / per frame | runs | chunks decoded | peak decoded "
         "MiB |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
}

std::string large_table_row(const std::string& name, bool shading, const std::string& json, int exit_code) {
  const std::string head = "| " + name + " | " + (shading ? "yes" : "no") + " | ";
  if (json.empty()) return head + "failed (exit " + std::to_string(exit_code) + ") | | | | | | | | | | | | |\n";
  const nlohmann::json j = nlohmann::json::parse(json);
  const bool chunked = j["read_as"] == "chunks";
  return head + j["read_as"].get<std::string>() + " | " + fixed(j["file_mib"], 0) + " | " + fixed(j["open_first_s"], 2) + " / " + fixed(j["open_second_s"], 2) + " | " + fixed(j["first_image_s"], 1) + " | " + fixed(j["median_frame_ms"], 0) + " | " +
         fixed(j["peak_rss_mib"], 0) + " | " + fixed(j["volume_mib"], 0) + " | " + fixed(j["texture_mib"], 0) + " | " +
         (j["paged"].get<bool>() ? std::to_string(j["pages_resident"].get<int64_t>()) : std::string("one texture")) +
         " | " + std::to_string(j["pages_uploaded_first"].get<int64_t>()) + " / " +
         std::to_string(j["pages_uploaded_per_frame"].get<int64_t>()) + " | " +
         std::to_string(j["page_runs"].get<int64_t>()) + " | " +
         (chunked ? std::to_string(j["chunks_decoded"].get<int64_t>()) + " | " + fixed(j["peak_decoded_mib"], 0)
                  : std::string("- | -")) +
         " |\n";
}

std::string large_ranks_rows(const std::string& name, const std::string& path, const std::string& self) {
  const std::string head = "| " + name + " | ";
  const std::string mpi = (std::filesystem::path(self).parent_path() / "lamina-mpi").string();
  if (!std::filesystem::exists(mpi)) return head + "lamina-mpi is not built | | | | |\n";
  const TemporaryPath image(path + ".ranks.png");
  const std::string command = "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -q --oversubscribe "
                              "--bind-to none -np 4 " + shell_quote(mpi) + " render " + shell_quote(path) +
                              " --width 512 --height 512 --azimuth 30 --elevation 20 --json --out " +
                              shell_quote(image.path) + " 2>&1";
  FILE* child = popen(command.c_str(), "r");
  if (!child) return head + "mpirun cannot be started | | | | |\n";
  std::string out;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof(buffer), child)) out.append(buffer, n);
  const int status = pclose(child);
  // The report is rank 0's last line that starts with '{'.
  const size_t line = out.rfind("\n{") == std::string::npos ? (out.rfind('{', 0) == 0 ? 0 : std::string::npos)
                                                          : out.rfind("\n{") + 1;
  if (status != 0 || line == std::string::npos)
    return head + "lamina-mpi failed (exit " + std::to_string(WEXITSTATUS(status)) + ") | | | | |\n";
  const nlohmann::json report = nlohmann::json::parse(out.substr(line), nullptr, false);
  if (report.is_discarded() || !report.contains("per_rank")) return head + "no report from lamina-mpi | | | | |\n";
  std::string rows;
  const double count = report.value("chunks", 0.0);
  for (const nlohmann::json& r : report["per_rank"]) {
    const double box = r.value("box_chunks", 0.0);
    rows += head + std::to_string(r.value("rank", 0)) + " | " + fixed(r.value("bytes_read", 0.0) / double(1 << 20), 1) +
            " | " + fixed(r.value("chunks_read", 0.0), 0) + " | " + fixed(box, 0) + " | " +
            (count > 0 ? fixed(100.0 * box / count, 1) + "%" : std::string("-")) + " |\n";
  }
  return rows;
}

void write_large_markdown(const std::string& path, const std::vector<std::string>& args, const std::string& table,
                          const std::string& ranks_rows) {
  std::string command = "lamina bench";
  for (const std::string& a : args) command += " " + a;
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) throw_usage("--markdown", "cannot write " + quote(path));
  std::string text = "<!-- Generated by `" + command + "`; rerun it to update, do not edit. -->\n\n"
                     "# lamina bench --large\n\n`" + command + "` on " + std::to_string(worker_count()) +
                     " cores. Times are wall clock on the machine as it was (a loaded machine makes them several-fold "
                     "slower); peak RSS is the whole process (getrusage).\n\n" + table;
  if (!ranks_rows.empty())
    text += "\n## The OME-Zarr on 4 ranks (lamina-mpi)\n\nEach rank's bytes read (its share of the brick-range pass "
            "and its box with ghosts), chunks decoded, and the chunks its box with ghosts touches, of the file's.\n\n"
            "| volume | rank | MiB read | chunks decoded | box chunks | of the chunks |\n|---|---|---|---|---|---|\n" +
            ranks_rows;
  const bool ok = std::fwrite(text.data(), 1, text.size(), out) == text.size();
  if (std::fclose(out) != 0 || !ok) throw_usage("--markdown", "cannot write " + quote(path));
}

}  // namespace lamina::bench
