// lamina-mpi render VOLUME [flags]: sort-last data-parallel slice3d under
// mpirun. Every rank renders the sample points of its box of the k-d
// decomposition (distributed/decomposition.h) with the global camera, plane
// lattice and volume box; IceT composites the partial images in visibility
// order (distributed/mpi/compositor.h); rank 0 writes the picture.
//
//   mpirun -np 4 lamina-mpi render head.nrrd --tf ct-bone --out head.png --json
//
// Errors: a rank that fails reports to the others at the next agreement
// point (after reading, after rendering), so no rank waits in a collective
// for one that has gone; rank 0 prints one line naming the failing rank and
// every rank exits with that error's code.
#include <mpi.h>

#include <chrono>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/args.h"
#include "cli/commands.h"
#include "common/error.h"
#include "distributed/decomposition.h"
#include "distributed/mpi/compositor.h"
#include "render/slice3d.h"
#include "transfer/transfer_table.h"

namespace lamina {
namespace {

struct MpiRenderOptions {
  std::string volume_path;
  std::string tf;
  int slices = 0;
  double sample_distance = 0;
  CameraParams camera;
  bool shading = false;
  bool mip = false;
  bool preintegrated = false;
  bool no_skip = false;
  bool no_termination = false;
  bool count_samples = false;
  glm::dvec3 background{0.0};
  std::string out = "lamina-mpi.png";
  std::string out_float;
  std::string backend = "auto";
  bool json = false;
};

struct Ranks {
  int rank = 0;
  int size = 1;
};

// The first failure among the ranks, agreed on by all of them: every rank
// calls agree() at the same points; a rank that caught an error passes it.
class Agreement {
 public:
  explicit Agreement(const Ranks& ranks) : ranks_(ranks) {}
  // Returns normally when no rank failed; otherwise throws, on every rank,
  // the failing rank's error prefixed with "rank R: ".
  void agree(const std::optional<Error>& local) {
    const int mine = local ? ranks_.rank : ranks_.size;
    int first = ranks_.size;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first == ranks_.size) return;
    int kind = local && first == ranks_.rank ? int(local->kind) : 0;
    std::string message = local && first == ranks_.rank ? local->what() : "";
    int length = int(message.size());
    MPI_Bcast(&kind, 1, MPI_INT, first, MPI_COMM_WORLD);
    MPI_Bcast(&length, 1, MPI_INT, first, MPI_COMM_WORLD);
    message.resize(size_t(length));
    MPI_Bcast(message.data(), length, MPI_CHAR, first, MPI_COMM_WORLD);
    throw Error(ErrorKind(kind), "rank " + std::to_string(first) + ": " + message);
  }

 private:
  Ranks ranks_;
};

template <typename Step>
auto agreed(Agreement& agreement, Step step) {
  std::optional<Error> failure;
  decltype(step()) result{};
  try {
    result = step();
  } catch (const Error& e) {
    failure = e;
  } catch (const std::exception& e) {
    failure = Error(ErrorKind::gl, e.what());
  }
  agreement.agree(failure);
  return result;
}

// Which bricks the transfer function leaves non-empty, for balancing only
// (each rank's renderer classifies exactly for itself).
std::vector<uint8_t> occupied_bricks(const BrickGrid& grid, const Volume& volume, const TransferFunction& tf) {
  const OpacityPrefix prefix = make_opacity_prefix(make_transfer_table(tf, volume));
  const std::vector<BrickRange> ranges = brick_ranges(grid, data_values(volume));
  std::vector<uint8_t> occupied(ranges.size());
  for (size_t b = 0; b < ranges.size(); ++b) occupied[b] = !is_transparent(prefix, ranges[b].lo, ranges[b].hi);
  return occupied;
}

// The pixels the box (volume frame) can cover, with a pixel of margin for
// the slab polygons' conservative growth; the whole frame when a corner is
// at or behind a perspective eye.
PixelRect covered_pixels(const Camera& camera, const Box& box) {
  const PixelRect all{0, 0, camera.width, camera.height};
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  for (int corner = 0; corner < 8; ++corner) {
    const glm::dvec3 p((corner & 1) ? box.max.x : box.min.x, (corner & 2) ? box.max.y : box.min.y,
                       (corner & 4) ? box.max.z : box.min.z);
    const glm::dvec3 v = p - (camera.perspective ? camera.eye : camera.center);
    const double depth = camera.perspective ? glm::dot(v, camera.forward) : 1.0;
    if (depth <= 1e-9) return all;
    const glm::dvec2 ndc(glm::dot(v, camera.right) / (depth * camera.half_height * camera.aspect()),
                         glm::dot(v, camera.up) / (depth * camera.half_height));
    const glm::dvec2 pixel((ndc.x + 1) / 2 * camera.width, (1 - ndc.y) / 2 * camera.height);
    lo = glm::min(lo, pixel);
    hi = glm::max(hi, pixel);
  }
  return {int(std::floor(lo.x)) - 1, int(std::floor(lo.y)) - 1, int(std::ceil(hi.x)) + 1, int(std::ceil(hi.y)) + 1};
}

// Front to back for this view (the eye and direction in the volume's frame).
std::vector<int> visibility_order(const Decomposition& d, const BrickGrid& grid, const Camera& volume_camera) {
  return ranks_front_to_back(d, grid, volume_camera.perspective, volume_camera.eye, volume_camera.forward);
}

int render(const std::vector<std::string>& args, const Ranks& ranks) {
  MpiRenderOptions o;
  cli::RawFlags raw;
  cli::FlagParser p("lamina-mpi render");
  p.positional("VOLUME", &o.volume_path, true, "volume file, as for lamina render, or phantom:NAME");
  p.option("tf", &o.tf, "transfer function: ParaView preset JSON file, preset name, or auto");
  p.option("slices", &o.slices, "N planes across the box's extent along the view direction");
  p.option("sample-distance", &o.sample_distance, "distance between planes in world units (default: 2 per voxel)");
  p.option("width", &o.camera.width, "image width in pixels (default 512)");
  p.option("height", &o.camera.height, "image height in pixels (default 512)");
  p.option("azimuth", &o.camera.azimuth, "degrees about +Y (SPEC 4)");
  p.option("elevation", &o.camera.elevation, "degrees about the camera's right axis; positive looks down");
  p.option("zoom", &o.camera.zoom, "zoom factor");
  p.flag("perspective", &o.camera.perspective, "30-degree perspective instead of orthographic");
  p.flag("shading", &o.shading, "gradient (Blinn-Phong headlight) shading");
  p.flag("mip", &o.mip, "maximum intensity projection");
  p.flag("preintegrated", &o.preintegrated, "pre-integrated transfer function");
  p.flag("no-skip", &o.no_skip, "turn empty-space skipping and early ray termination off");
  p.flag("no-termination", &o.no_termination,
         "keep empty-space skipping, turn early ray termination off (each rank terminates on its own "
         "opacity, so with it the image may differ from one process's by up to 1/4096)");
  p.flag("count-samples", &o.count_samples, "count each rank's ray samples (--json reports them)");
  p.option("background", &o.background, "background R,G,B in [0,1] (default 0,0,0)");
  p.option("out", &o.out, "PNG rank 0 writes (default lamina-mpi.png)");
  p.option("out-float", &o.out_float, "PFM rank 0 writes");
  p.option("backend", &o.backend, "GL context on every rank: egl, osmesa or auto");
  p.flag("json", &o.json, "rank 0 prints one JSON line with per-rank render and composite times and work");
  cli::add_raw_flags(p, raw);
  if (!p.parse(args)) return 0;
  if (o.camera.width < 1 || o.camera.width > 16384) throw_usage("--width", "expected 1..16384");
  if (o.camera.height < 1 || o.camera.height > 16384) throw_usage("--height", "expected 1..16384");
  if (!(o.camera.zoom > 0)) throw_usage("--zoom", "must be > 0");
  if (p.given("slices") && p.given("sample-distance"))
    throw_usage("--slices", "give either --slices or --sample-distance, not both");
  if (o.shading && o.mip) throw_usage("--shading", "cannot be combined with --mip");
  if (o.preintegrated && o.mip) throw_usage("--preintegrated", "cannot be combined with --mip");

  Agreement agreement(ranks);
  using clock = std::chrono::steady_clock;
  const auto read_start = clock::now();
  // Each rank reads the whole volume for now; paged bricks will let it read its box and ghosts only.
  const auto volume = agreed(agreement, [&] {
    return std::make_shared<Volume>(cli::load_volume_argument(o.volume_path, cli::raw_params(p, raw)));
  });
  const TransferFunction tf = agreed(agreement, [&] { return resolve_transfer_function(o.tf, *volume); });
  const double read_ms = std::chrono::duration<double, std::milli>(clock::now() - read_start).count();

  const Slice3dOptions slice3d_options;
  const BrickGrid grid = make_brick_grid(volume->dims, volume->spacing, slice3d_options.brick_size);
  const Decomposition decomposition =
      decompose_bricks(grid, occupied_bricks(grid, *volume, tf), {.ranks = ranks.size});
  const BrickBox mine = decomposition.rank_boxes[size_t(ranks.rank)];
  const Camera camera = make_volume_camera(*volume, o.camera);
  const Camera volume_camera = camera_in_volume_frame(camera, *volume);

  RenderParams params;
  params.slices = o.slices;
  params.sample_distance = o.sample_distance;
  params.shading = o.shading;
  params.mip = o.mip;
  params.preintegrated = o.preintegrated;
  params.skip_empty_space = !o.no_skip;
  params.early_termination = !o.no_skip && !o.no_termination;
  params.count_samples = o.count_samples;
  params.owned_bricks = mine;

  struct Rendered {
    Image colour, maximum;
    FrameStats stats;
    double render_ms = 0;
    std::string gl_renderer;
  };
  const Rendered rendered = agreed(agreement, [&] {
    auto context = create_offscreen_context(parse_backend(o.backend, "--backend"));
    Slice3dRenderer renderer(*context, slice3d_options);
    renderer.share_volume(volume);
    renderer.set_transfer_function(tf);
    const auto start = clock::now();
    Rendered r;
    r.stats = renderer.draw(camera, params);
    context->finish();
    r.render_ms = std::chrono::duration<double, std::milli>(clock::now() - start).count();
    r.colour = renderer.read_image();
    if (o.mip) r.maximum = renderer.read_mip_maximum();
    r.gl_renderer = context->gl_renderer();
    return r;
  });

  IcetCompositor compositor(MPI_COMM_WORLD);
  const PixelRect covered = brick_count(mine) > 0 ? covered_pixels(volume_camera, brick_box_bounds(grid, mine))
                                                  : PixelRect{};
  CompositeStats composite_stats;
  const Image image = o.mip ? compositor.composite_maximum(rendered.colour, rendered.maximum, covered, &composite_stats)
                            : compositor.composite_blend(rendered.colour, covered,
                                                         visibility_order(decomposition, grid, volume_camera),
                                                         &composite_stats);

  // Per-rank figures to rank 0: render ms, composite ms, read ms, voxel bytes held, samples, bricks.
  const double mine_figures[7] = {rendered.render_ms,
                                  composite_stats.composite_ms,
                                  read_ms,
                                  double(volume->voxels.size()),
                                  double(rendered.stats.samples),
                                  double(brick_count(mine)),
                                  decomposition.rank_weights[size_t(ranks.rank)]};
  std::vector<double> figures(size_t(ranks.size) * 7);
  MPI_Gather(mine_figures, 7, MPI_DOUBLE, figures.data(), 7, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (ranks.rank != 0) return 0;

  const glm::vec3 background(o.background);
  write_png(o.out, image, background);
  if (!o.out_float.empty()) write_pfm(o.out_float, image, background);
  if (o.json) {
    nlohmann::json per_rank = nlohmann::json::array();
    for (int r = 0; r < ranks.size; ++r) {
      const double* f = figures.data() + size_t(r) * 7;
      per_rank.push_back({{"rank", r},
                          {"render_ms", f[0]},
                          {"composite_ms", f[1]},
                          {"read_ms", f[2]},
                          {"bytes_read", int64_t(f[3])},
                          {"samples", int64_t(f[4])},
                          {"bricks", int64_t(f[5])},
                          {"work", f[6]}});
    }
    std::cout << nlohmann::json{{"ranks", ranks.size},
                                {"mode", o.mip ? "slice3d-mip" : "slice3d"},
                                {"volume", volume->source},
                                {"tf", tf.name},
                                {"width", o.camera.width},
                                {"height", o.camera.height},
                                {"gl_renderer", rendered.gl_renderer},
                                {"imbalance", imbalance(decomposition.rank_weights)},
                                {"per_rank", per_rank},
                                {"out", o.out}}
                     .dump()
              << "\n";
  } else {
    std::cout << o.out << "\n";
  }
  return 0;
}

}  // namespace
}  // namespace lamina

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  lamina::Ranks ranks;
  MPI_Comm_rank(MPI_COMM_WORLD, &ranks.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks.size);
  const std::vector<std::string> args(argv + 1, argv + argc);
  int code = 0;
  try {
    if (args.empty() || args[0] != "render")
      lamina::throw_usage("lamina-mpi", "expected the command 'render' (lamina-mpi render VOLUME [flags])");
    code = lamina::render({args.begin() + 1, args.end()}, ranks);
  } catch (const lamina::Error& e) {
    // Usage errors and agreed failures are the same on every rank: rank 0 speaks.
    if (ranks.rank == 0) std::cerr << "lamina-mpi: " << e.what() << "\n";
    code = int(e.kind);
  }
  MPI_Finalize();
  return code;
}
