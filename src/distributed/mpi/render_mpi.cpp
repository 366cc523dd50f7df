// lamina-mpi render VOLUME [flags]: sort-last data-parallel slice3d under
// mpirun (main also runs `lamina-mpi serve`: serve_mpi.cpp). Every rank
// renders the sample points of its box of the k-d decomposition
// (distributed/decomposition.h) with the global camera, plane lattice and
// volume box; IceT composites the partial images in visibility order
// (distributed/mpi/compositor.h); rank 0 writes the picture.
//
//   mpirun -np 4 lamina-mpi render head.nrrd --tf ct-bone --out head.png --json
//
// No rank reads or holds the whole volume (distributed/volume_parts.h): the
// brick-range pass is split by z-layers of bricks and its ranges gathered on
// every rank, which then all build the same decomposition; each rank reads
// its box and the ghost voxels its frame samples beyond it, and its renderer
// holds only those (Slice3dRenderer::share_volume_part). A .pvti is read by
// region, from the piece files a region overlaps; an OME-Zarr or HDF5 file
// by region, decoding only the chunks a region overlaps; other files through
// read_volume, whose voxels may be a memory-mapped view of the file (then
// touching a region reads only it) or, from a reader that decodes the whole
// file, are dropped once the rank has copied its regions.
//
// Errors: a rank that fails reports to the others at the next agreement
// point (after reading, after rendering), so no rank waits in a collective
// for one that has gone; rank 0 prints one line naming the failing rank and
// every rank exits with that error's code.
#include <mpi.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>

#include "lamina/cli/args.h"
#include "lamina/cli/commands.h"
#include "lamina/cli/scene_args.h"
#include "lamina/cli/serve_args.h"
#include "lamina/common/error.h"
#include "lamina/distributed/decomposition.h"
#include "lamina/distributed/mpi/agreement.h"
#include "lamina/distributed/mpi/compositor.h"
#include "lamina/distributed/volume_parts.h"
#include "lamina/paging/page_fill.h"
#include "lamina/render/slice3d/renderer.h"
#include "lamina/transfer/transfer_table.h"
#include "lamina/volume/chunked_volume.h"

namespace lamina {
namespace {

struct MpiRenderOptions {
  std::string volume_path;
  cli::SceneFlags scene;
  bool no_termination = false;
  int gpu_memory_mb = 0;
};

// Which bricks the transfer function leaves non-empty, for balancing only
// (each rank's renderer classifies exactly for itself).
std::vector<uint8_t> occupied_bricks(const std::vector<BrickRange>& ranges, const Volume& geometry,
                                     const TransferFunction& tf) {
  const OpacityPrefix prefix = make_opacity_prefix(make_transfer_table(tf, geometry));
  std::vector<uint8_t> occupied(ranges.size());
  for (size_t b = 0; b < ranges.size(); ++b) occupied[b] = !is_transparent(prefix, ranges[b].lo, ranges[b].hi);
  return occupied;
}

// Where a rank's samples come from, and how many bytes of voxel data it has read.
class VolumeSource {
 public:
  VolumeSource() = default;
  VolumeSource(const std::string& path, const std::optional<RawParams>& raw, const ReadParams& params)
      : params_(params) {
    std::string name = path;
    for (char& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (!raw && name.ends_with(".pvti")) {
      pvti_ = read_pvti_layout(read_bytes(path, nullptr), path, params);
      dims_ = pvti_->dims;
    } else if (!raw && is_chunked_path(path)) {
      chunked_ = open_chunked_volume(path, params);
      dims_ = chunked_->geometry().dims;
    } else {
      whole_ = std::make_shared<const Volume>(cli::load_volume_argument(path, raw, params));
      dims_ = whole_->dims;
    }
  }

  const glm::ivec3& dims() const { return dims_; }
  // "pieces": a .pvti read by region; "chunks": an OME-Zarr or HDF5 file
  // read by region; "view": voxels mapped from the file; "whole": a reader
  // that read and decoded the whole file.
  std::string reading() const {
    if (pvti_) return "pieces";
    if (chunked_) return "chunks";
    return whole_voxel_bytes_ || !whole_->voxels.is_view() ? "whole" : "view";
  }
  // Chunks decoded so far, chunks touched (decoded or found in the chunk
  // cache) and the chunk count (0 unless the file is chunked).
  int64_t chunks_decoded() const { return chunked_ ? chunked_->stats().chunks_decoded : 0; }
  int64_t chunks_touched() const {
    return chunked_ ? chunked_->stats().chunks_decoded + chunked_->stats().cache_hits : 0;
  }
  int64_t chunk_count() const { return chunked_ ? chunked_->chunk_count() : 0; }
  // The chunk size of a chunked file.
  std::optional<glm::ivec3> chunk_dims() const {
    if (!chunked_) return std::nullopt;
    return chunked_->chunk_dims();
  }
  // The geometry of the whole: for a .pvti, `reader` reads it from the
  // sample at 0 (the type and axes come from the pieces), the others take
  // it from broadcast_geometry.
  Volume geometry(bool reader, int64_t& bytes) const {
    if (chunked_) return volume_geometry(chunked_->geometry());
    if (!pvti_) return volume_geometry(*whole_);
    Volume g;
    if (reader) g = volume_geometry(read_pvti_region(*pvti_, glm::ivec3(0), glm::ivec3(1), params_, counted(bytes)));
    g.source = pvti_->source;
    g.dims = dims_;
    return g;
  }

  // Reads this rank's share of the brick-range pass (its z-layers of bricks,
  // or its piece files) and widens `ranges` and `stored` by its samples.
  void add_range_share(const BrickGrid& grid, int rank, int ranks, std::vector<BrickRange>& ranges, ValueRange& stored,
                       int64_t& bytes) const {
    const auto add = [&](const Volume& part, const glm::ivec3& first) {
      add_to_brick_ranges(grid, part, first, ranges);
      stored = {std::min(stored.min, part.stored_range.min), std::max(stored.max, part.stored_range.max)};
    };
    if (pvti_) {
      std::vector<int64_t> voxels;
      for (const PvtiPiece& piece : pvti_->pieces) voxels.push_back(int64_t(piece.dims.x) * piece.dims.y * piece.dims.z);
      for (size_t index : pvti_piece_share(voxels, rank, ranks)) {
        const PvtiPiece& piece = pvti_->pieces[index];
        const Volume part = read_vti_memory(read_bytes(piece.path, &bytes), piece.path, params_);
        if (part.dims != piece.dims)
          throw_bad_input(pvti_->source, "piece " + quote(piece.path) + " holds another Extent than the .pvti gives");
        add(part, piece.first);
      }
      return;
    }
    if (chunked_) {
      // Whole z-layers of chunks, so that each chunk is decoded by one rank only.
      const int layers = chunked_->chunk_counts().z, thickness = chunked_->chunk_dims().z;
      const int lo = int(int64_t(rank) * layers / std::max(ranks, 1)) * thickness;
      const int hi = std::min(int(int64_t(rank + 1) * layers / std::max(ranks, 1)) * thickness, dims_.z);
      if (hi > lo) add(read_chunks({{0, 0, lo}, {dims_.x, dims_.y, hi - lo}}, bytes), {0, 0, lo});
      return;
    }
    const VoxelRegion region = layer_share_region(grid, brick_layer_share(grid, rank, ranks));
    if (region.empty()) return;
    // Whole x-y slices are contiguous: a view of them, no copy.
    Volume slab = volume_geometry(*whole_);
    slab.dims = region.dims;
    const size_t size = voxel_size(whole_->type);
    slab.voxels = VoxelBuffer::view(whole_->voxels.data() + whole_->index(0, 0, region.first.z) * size,
                                    size_t(region.count()) * size, whole_);
    update_stored_range(slab);
    bytes += region.count() * int64_t(size);
    add(slab, region.first);
  }

  // The samples of `region`; `bytes` counts the voxel data read for them.
  Volume read(const VoxelRegion& region, int64_t& bytes) {
    if (pvti_) return read_pvti_region(*pvti_, region.first, region.dims, params_, counted(bytes));
    if (chunked_) return read_chunks(region, bytes);
    bytes += region.count() * int64_t(voxel_size(whole_->type));
    return copy_region(*whole_, region);
  }

  // Once the rank has its regions: a whole volume its reader decoded is dropped.
  void release() {
    if (whole_ && !whole_->voxels.is_view()) {
      whole_voxel_bytes_ = int64_t(whole_->voxels.size());
      whole_.reset();
    }
  }
  // The voxel bytes the reader itself read (the whole file's, when it decoded it all).
  int64_t reader_bytes() const { return whole_voxel_bytes_; }

 private:
  // A region of a chunked file; `bytes` counts the compressed bytes its chunks took.
  Volume read_chunks(const VoxelRegion& region, int64_t& bytes) const {
    const int64_t before = chunked_->stats().bytes_read;
    Volume part = chunked_->read_region(region.first, region.dims);
    bytes += chunked_->stats().bytes_read - before;
    return part;
  }
  static PieceReader counted(int64_t& bytes) {
    return [&bytes](const std::string& piece) { return read_bytes(piece, &bytes); };
  }
  static std::string read_bytes(const std::string& path, int64_t* bytes) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw_bad_input(path, "cannot be opened");
    std::string data((std::istreambuf_iterator<char>(in)), {});
    if (in.bad()) throw_bad_input(path, "cannot be read");
    if (bytes) *bytes += int64_t(data.size());
    return data;
  }

  ReadParams params_;
  std::optional<PvtiLayout> pvti_;
  std::shared_ptr<ChunkedVolume> chunked_;
  std::shared_ptr<const Volume> whole_;
  glm::ivec3 dims_{0};
  int64_t whole_voxel_bytes_ = 0;
};

// The geometry rank 0 read, on every rank (a .pvti's type and axes come
// from its pieces, so they are known only where a region was read).
void broadcast_geometry(Volume& g) {
  double packed[21];
  packed[0] = double(g.type);
  for (int a = 0; a < 3; ++a) {
    packed[1 + a] = g.dims[a];
    packed[4 + a] = g.spacing[a];
    packed[7 + a] = g.origin[a];
    for (int b = 0; b < 3; ++b) packed[10 + 3 * a + b] = g.direction[a][b];
  }
  packed[19] = g.rescale_slope;
  packed[20] = g.rescale_intercept;
  MPI_Bcast(packed, 21, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  g.type = VoxelType(int(packed[0]));
  for (int a = 0; a < 3; ++a) {
    g.dims[a] = int(packed[1 + a]);
    g.spacing[a] = packed[4 + a];
    g.origin[a] = packed[7 + a];
    for (int b = 0; b < 3; ++b) g.direction[a][b] = packed[10 + 3 * a + b];
  }
  g.rescale_slope = packed[19];
  g.rescale_intercept = packed[20];
}

// The ranges and the stored range over every rank's share: the whole pass's.
void reduce_ranges(std::vector<BrickRange>& ranges, ValueRange& stored) {
  std::vector<float> lo(ranges.size()), hi(ranges.size());
  for (size_t b = 0; b < ranges.size(); ++b) {
    lo[b] = ranges[b].lo;
    hi[b] = ranges[b].hi;
  }
  // In chunks: MPI counts are ints, a grid may have more bricks.
  constexpr size_t chunk = size_t(1) << 28;
  for (size_t at = 0; at < lo.size(); at += chunk) {
    const int n = int(std::min(chunk, lo.size() - at));
    MPI_Allreduce(MPI_IN_PLACE, lo.data() + at, n, MPI_FLOAT, MPI_MIN, MPI_COMM_WORLD);
    MPI_Allreduce(MPI_IN_PLACE, hi.data() + at, n, MPI_FLOAT, MPI_MAX, MPI_COMM_WORLD);
  }
  for (size_t b = 0; b < ranges.size(); ++b) ranges[b] = {lo[b], hi[b]};
  MPI_Allreduce(MPI_IN_PLACE, &stored.min, 1, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &stored.max, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
}

// Front to back for this view (the eye and direction in the volume's frame).
std::vector<int> visibility_order(const Decomposition& d, const BrickGrid& grid, const Camera& volume_camera) {
  return ranks_front_to_back(d, grid, volume_camera.perspective, volume_camera.eye, volume_camera.forward);
}

int render(const std::vector<std::string>& args, const Ranks& ranks) {
  MpiRenderOptions o;
  cli::RawFlags raw;
  cli::ArrayFlags array;
  cli::FlagParser p("lamina-mpi render");
  p.positional("VOLUME", &o.volume_path, true, "volume file, as for lamina render, or phantom:NAME");
  cli::add_scene_flags(p, o.scene,
                       {.out = "PNG rank 0 writes (default lamina-mpi.png)",
                        .count_samples = "count each rank's ray samples (--json reports them)",
                        .json = "rank 0 prints one JSON line with per-rank render and composite times, bytes "
                                "read and work"});
  p.flag("no-termination", &o.no_termination,
         "keep empty-space skipping, turn early ray termination off (each rank terminates on its own "
         "opacity, so with it the image may differ from one process's by up to 1/4096)");
  p.option("gpu-memory", &o.gpu_memory_mb,
           "texture memory in MB each rank's textures may take, as for lamina render; a rank pages its box beyond it");
  cli::add_raw_flags(p, raw);
  cli::add_array_flags(p, array);
  if (!p.parse(args)) return 0;
  cli::SceneFlags& scene = o.scene;
  cli::check_scene_flags(p, scene);
  if (o.gpu_memory_mb < 0) throw_usage("--gpu-memory", "must be >= 0");
  // Both read every voxel's value, which no rank holds.
  if (scene.tf.tf == "auto") throw_usage("--tf", "auto needs every voxel's histogram; lamina-mpi takes a preset or a file");
  if (scene.out.empty()) scene.out = "lamina-mpi.png";
  const std::optional<Backend> backend = parse_backend(scene.backend, "--backend");

  Agreement agreement(ranks);
  using clock = std::chrono::steady_clock;
  const auto read_start = clock::now();
  const Slice3dOptions slice3d_options;
  ReadParams read_params = cli::read_params(array, raw);
  // The ranks find the stored range from their shares of the range pass.
  read_params.find_stored_range = false;

  // The geometry (a .pvti's from a sample rank 0 reads), then the
  // brick-range pass, each rank reading a share no other reads.
  struct Opened {
    VolumeSource source;
    Volume geometry;
    int64_t bytes = 0;
  };
  Opened opened = agreed(agreement, [&] {
    Opened s;
    s.source = VolumeSource(o.volume_path, raw_params(p, raw), read_params);
    s.geometry = s.source.geometry(ranks.rank == 0, s.bytes);
    return s;
  });
  VolumeSource& source = opened.source;
  Volume& geometry = opened.geometry;
  broadcast_geometry(geometry);
  const BrickGrid grid = make_brick_grid(geometry.dims, geometry.spacing, slice3d_options.brick_size);
  std::vector<BrickRange> ranges = empty_brick_ranges(grid);
  geometry.stored_range = {INFINITY, -INFINITY};
  int64_t range_bytes = opened.bytes;
  agreed(agreement, [&] {
    source.add_range_share(grid, ranks.rank, ranks.size, ranges, geometry.stored_range, range_bytes);
    return 0;
  });
  const int64_t range_chunks = source.chunks_touched();
  reduce_ranges(ranges, geometry.stored_range);

  const TransferFunction tf = agreed(agreement, [&] {
    TransferFunction t = cli::resolve_transfer_function_flags(scene.tf, geometry);
    if (t.categorical) throw_usage("--tf", "a categorical transfer function reads every label; lamina-mpi has none");
    return t;
  });
  const DecompositionParams split = source.chunk_dims()
                                        ? chunked_decomposition(ranks.size, *source.chunk_dims(), grid.brick_size)
                                        : DecompositionParams{.ranks = ranks.size};
  const Decomposition decomposition = decompose_bricks(grid, occupied_bricks(ranges, geometry, tf), split);
  const BrickBox mine = decomposition.rank_boxes[size_t(ranks.rank)];
  const Camera camera = make_volume_camera(geometry, scene.view.camera);
  const Camera volume_camera = camera_in_volume_frame(camera, geometry);

  RenderParams params = cli::scene_render_params(scene);
  params.early_termination = !scene.no_skip && !o.no_termination;
  params.texture_budget_mb = o.gpu_memory_mb;
  params.owned_bricks = mine;

  // The rank's box and the ghost voxels its frame samples beyond it.
  const VoxelRegion part_region = owned_region(grid, mine, slice3d_ghost_voxels(geometry, camera, params));
  int64_t box_bytes = 0;
  const auto part = agreed(agreement, [&] {
    std::shared_ptr<const Volume> samples;
    if (!part_region.empty()) samples = std::make_shared<const Volume>(source.read(part_region, box_bytes));
    source.release();
    return samples;
  });
  const int64_t box_chunks = source.chunks_touched() - range_chunks;
  const double read_ms = std::chrono::duration<double, std::milli>(clock::now() - read_start).count();
  const int64_t bytes_read = source.reader_bytes() > 0 ? source.reader_bytes() : range_bytes + box_bytes;

  struct Rendered {
    Image colour, maximum;
    FrameStats stats;
    double render_ms = 0;
    std::string gl_renderer;
  };
  const Rendered rendered = agreed(agreement, [&] {
    Rendered r;
    // A rank with no bricks has nothing to draw: its image is transparent.
    if (!part) {
      r.colour = r.maximum = Image(scene.view.camera.width, scene.view.camera.height);
      return r;
    }
    auto context = create_offscreen_context(backend);
    context->set_paths(cli::scene_gl_paths(scene));
    Slice3dRenderer renderer(*context, slice3d_options);
    renderer.share_volume_part({geometry, part, part_region.first, ranges});
    renderer.set_transfer_function(tf);
    const auto start = clock::now();
    r.stats = renderer.draw(camera, params);
    context->finish();
    r.render_ms = std::chrono::duration<double, std::milli>(clock::now() - start).count();
    r.colour = renderer.read_image();
    if (scene.view.mip) r.maximum = renderer.read_mip_maximum();
    r.gl_renderer = context->gl_renderer();
    return r;
  });

  IcetCompositor compositor(MPI_COMM_WORLD);
  const PixelRect covered = brick_count(mine) > 0 ? covered_pixels(volume_camera, brick_box_bounds(grid, mine))
                                                  : PixelRect{};
  CompositeStats composite_stats;
  const Image image = scene.view.mip
                          ? compositor.composite_maximum(rendered.colour, rendered.maximum, covered, &composite_stats)
                          : compositor.composite_blend(rendered.colour, covered,
                                                       visibility_order(decomposition, grid, volume_camera),
                                                       &composite_stats);

  // Per-rank figures to rank 0.
  const std::vector<std::pair<const char*, double>> mine_figures = {
      {"render_ms", rendered.render_ms},
      {"composite_ms", composite_stats.composite_ms},
      {"read_ms", read_ms},
      {"bytes_read", double(bytes_read)},
      {"range_bytes", double(range_bytes)},
      {"box_bytes", double(box_bytes)},
      {"chunks_read", double(source.chunks_decoded())},
      {"range_chunks", double(range_chunks)},
      {"box_chunks", double(box_chunks)},
      {"texture_bytes", double(rendered.stats.texture_bytes)},
      {"samples", double(rendered.stats.samples)},
      {"bricks", double(brick_count(mine))},
      {"work", decomposition.rank_weights[size_t(ranks.rank)]}};
  const int n = int(mine_figures.size());
  std::vector<double> local, figures(size_t(ranks.size) * size_t(n));
  for (const auto& f : mine_figures) local.push_back(f.second);
  MPI_Gather(local.data(), n, MPI_DOUBLE, figures.data(), n, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (ranks.rank != 0) return 0;

  const glm::vec3 background(scene.view.background);
  write_png(scene.out, image, background);
  if (!scene.out_float.empty()) write_pfm(scene.out_float, image, background);
  if (scene.json) {
    nlohmann::json per_rank = nlohmann::json::array();
    for (int r = 0; r < ranks.size; ++r) {
      nlohmann::json entry = {{"rank", r}};
      for (int f = 0; f < n; ++f) {
        const double v = figures[size_t(r) * size_t(n) + size_t(f)];
        const std::string name = mine_figures[size_t(f)].first;
        if (name.ends_with("_ms") || name == "work") entry[name] = v;
        else entry[name] = int64_t(v);
      }
      per_rank.push_back(entry);
    }
    std::cout << nlohmann::json{{"ranks", ranks.size},
                                {"mode", scene.view.mip ? "slice3d-mip" : "slice3d"},
                                {"volume", geometry.source},
                                {"reading", source.reading()},
                                {"volume_bytes", geometry.voxel_count() * int64_t(voxel_size(geometry.type))},
                                {"chunks", source.chunk_count()},
                                {"tf", tf.name},
                                {"width", scene.view.camera.width},
                                {"height", scene.view.camera.height},
                                {"gl_renderer", rendered.gl_renderer},
                                {"imbalance", imbalance(decomposition.rank_weights)},
                                {"per_rank", per_rank},
                                {"out", scene.out}}
                     .dump()
              << "\n";
  } else {
    std::cout << scene.out << "\n";
  }
  return 0;
}

}  // namespace
}  // namespace lamina

namespace lamina {
int serve_mpi(const std::vector<std::string>& args, const Ranks& ranks);
}

int main(int argc, char** argv) {
  // serve's render thread calls MPI (one thread at a time), and its stop
  // signals are blocked before MPI starts threads of its own.
  const bool serving = argc > 1 && std::string_view(argv[1]) == "serve";
  if (serving) lamina::cli::block_stop_signals();
  int provided = 0;
  MPI_Init_thread(&argc, &argv, serving ? MPI_THREAD_SERIALIZED : MPI_THREAD_SINGLE, &provided);
  lamina::Ranks ranks;
  MPI_Comm_rank(MPI_COMM_WORLD, &ranks.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks.size);
  const std::vector<std::string> args(argv + 1, argv + argc);
  int code = 0;
  try {
    if (serving && provided < MPI_THREAD_SERIALIZED)
      throw lamina::Error(lamina::ErrorKind::usage, "serve: this MPI does not allow calls from a second thread");
    if (serving) code = lamina::serve_mpi({args.begin() + 1, args.end()}, ranks);
    else if (!args.empty() && args[0] == "render") code = lamina::render({args.begin() + 1, args.end()}, ranks);
    else
      throw lamina::Error(lamina::ErrorKind::usage,
                          "expected the command 'render' or 'serve' (lamina-mpi render VOLUME [flags], lamina-mpi "
                          "serve VOLUME... [flags])");
  } catch (const lamina::Error& e) {
    // Usage errors and agreed failures are the same on every rank: rank 0 speaks.
    if (ranks.rank == 0) std::cerr << "lamina-mpi: " << e.what() << "\n";
    code = int(e.kind);
  }
  MPI_Finalize();
  return code;
}
