// lamina mesh VOLUME --iso V[,V2,...] --out FILE: the isosurfaces of the
// trilinear interpolant as one mesh file (PLY, STL, OBJ or glTF by extension);
// --json prints one line with the mesh's counts and topology checks.
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lamina/cli/commands.h"
#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/surface/isosurface.h"
#include "lamina/surface/mesh_io.h"
#include "lamina/surface/mesh_topology.h"
#include "lamina/surface/paged_isosurface.h"
#include "lamina/surface/smoothing.h"
#include "lamina/volume/chunked_volume.h"

namespace lamina::cli {

namespace {

std::vector<double> parse_isovalues(const std::string& text) {
  std::vector<double> values;
  std::stringstream list(text);
  for (std::string item; std::getline(list, item, ',');) values.push_back(parse_double("--iso", item));
  if (values.empty()) throw_usage("--iso", "expected one or more isovalues, e.g. --iso 500 or --iso 300,900");
  return values;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

}  // namespace

int mesh_command(const std::vector<std::string>& args) {
  std::string path, iso_text, out;
  bool json = false, face_normals = false, no_checks = false;
  int threads = 0;
  int memory_mb = 0;
  smoothing_params smoothing;
  smoothing.iterations = 0;
  RawFlags raw;
  ArrayFlags array;
  FlagParser parser("lamina mesh");
  parser.positional("VOLUME", &path, true, "volume file or phantom:NAME");
  parser.option("iso", &iso_text, "isovalue(s) in data values, comma-separated (required)");
  parser.option("out", &out, "mesh file: .ply, .stl, .obj or .glb (required unless --json)");
  parser.flag("json", &json, "print one JSON line: counts, topology checks, extraction time");
  parser.flag("no-checks", &no_checks, "with --json: counts and time only, without the topology checks");
  parser.flag("face-normals", &face_normals, "normals from the triangles instead of the volume's gradient");
  parser.option("threads", &threads, "extraction threads (default: every core)");
  parser.option("smooth", &smoothing.iterations,
                "Taubin lambda|mu smoothing iterations that keep the volume (default 0: the exact isosurface); "
                "normals become the smoothed triangles'");
  parser.option("memory", &memory_mb,
                "host memory in MB the samples held, the extraction and the mesh may take (default: no limit); "
                "a larger OME-Zarr or HDF5 volume is extracted from its chunks a stage at a time");
  add_raw_flags(parser, raw);
  add_array_flags(parser, array);
  if (!parser.parse(args)) return 0;
  if (!parser.given("iso")) throw_usage("--iso", "required (e.g. --iso 500)");
  if (out.empty() && !json) throw_usage("--out", "required unless --json (e.g. --out surface.ply)");
  if (threads < 0) throw_usage("--threads", "expected 0 (every core) or more");
  if (memory_mb < 0) throw_usage("--memory", "must be >= 0");
  if (smoothing.iterations < 0) throw_usage("--smooth", "expected 0 (none) or more iterations");
  isosurface_params params;
  params.isovalues = parse_isovalues(iso_text);
  params.normals = face_normals ? surface_normals::faces : surface_normals::gradient;
  params.threads = threads;
  if (!out.empty()) mesh_format_of(out);

  ReadParams read = read_params(array, raw);
  read.memory_mb = memory_mb;
  // A chunked file above a quarter of the budget stays in its chunks (what
  // extract_isosurface_paged decodes a stage at a time).
  read.chunked_reading = ReadParams::ChunkedReading::when_large;
  read.chunked_page_bytes = memory_mb > 0 ? (uint64_t(memory_mb) << 20) / 4 : 0;
  // A .pvti above a quarter of the budget is read a stage of layers at a time from its pieces.
  const std::optional<RawParams> raw_given = raw_params(parser, raw);
  std::optional<layered_volume> layered;
  if (memory_mb > 0 && !raw_given && path.ends_with(".pvti")) {
    layered = open_pvti_layers(path, read);
    const Volume& g = layered->geometry;
    if (uint64_t(g.voxel_count()) * voxel_size(g.type) > (uint64_t(memory_mb) << 20) / 4)
      find_stored_range(*layered);
    else
      layered.reset();
  }
  const Volume volume = layered ? layered->geometry : load_volume_argument(path, raw_given, read);
  const ValueRange range = data_range(volume);
  for (double iso : params.isovalues)
    if (!(iso >= range.min && iso <= range.max))
      throw_bad_input(volume.source, "the isovalue " + number(iso) + " is outside the data range [" +
                                         number(range.min) + ", " + number(range.max) + "]");

  // The wall time, and the CPU time of all the process's threads (what a
  // loaded machine does not inflate).
  const auto cpu_ms = [] {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
  };
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = cpu_ms();
  const isosurface_budget budget{
      .memory_mb = memory_mb, .topology_checks = json && !no_checks, .smoothing = smoothing.iterations > 0};
  surface_mesh mesh = layered ? extract_isosurface_by_layers(volume, layered->read, layered->stage_layers, params, budget)
                              : extract_isosurface_paged(volume, params, budget);
  const double extract_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const double extract_cpu_ms = cpu_ms() - cpu_start;
  for (size_t s = 0; s < params.isovalues.size(); ++s)
    if (mesh.surface_first_triangle[s + 1] == mesh.surface_first_triangle[s])
      throw_bad_input(volume.source, "no surface at the isovalue " + number(params.isovalues[s]) +
                                         " (no sample pair crosses it)");
  const auto smooth_start = std::chrono::steady_clock::now();
  smooth_mesh(mesh, smoothing);
  const double smooth_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - smooth_start).count();
  if (!out.empty()) write_mesh(out, mesh);

  if (json) {
    nlohmann::json line = {{"volume", volume.source},
                           {"isovalues", params.isovalues},
                           {"vertices", mesh.positions.size()},
                           {"triangles", mesh.triangles.size()},
                           {"extract_ms", extract_ms},
                           {"extract_cpu_ms", extract_cpu_ms},
                           {"threads", worker_count(threads)},
                           {"samples", layered         ? "pieces"
                                       : volume.chunks ? "chunks"
                                       : volume.voxels.mapping() ? "mapped"
                                                                 : "memory"}};
    if (memory_mb > 0) line["memory_mb"] = memory_mb;
    if (smoothing.iterations > 0) {
      line["smooth"] = smoothing.iterations;
      line["smooth_ms"] = smooth_ms;
    }
    if (!no_checks) {
      const mesh_topology t = measure_topology(mesh.positions, mesh.triangles);
      line["components"] = t.components;
      line["euler_characteristic"] = t.euler_characteristic();
      line["boundary_edges"] = t.boundary_edges;
      line["nonmanifold_edges"] = t.nonmanifold_edges;
      line["degenerate_triangles"] = t.degenerate_triangles;
    }
    if (!out.empty()) line["out"] = out;
    std::cout << line.dump() << "\n";
  } else {
    std::cout << out << "\n";
  }
  return 0;
}

}  // namespace lamina::cli
