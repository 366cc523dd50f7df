#include "lamina/distributed/mpi/serve_ranks.h"

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "lamina/common/error.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/distributed/decomposition.h"
#include "lamina/distributed/volume_parts.h"
#include "lamina/paging/coarse_level.h"
#include "lamina/paging/page_fill.h"
#include "lamina/render/coarse_render.h"
#include "lamina/render/slice3d/renderer.h"
#include "lamina/serve/view_frame.h"

namespace lamina {

namespace {

using json = nlohmann::json;

constexpr int kRequestTag = 36;
// A worker's wait between looks for the next request: short beside a frame,
// long enough that idle workers cost no CPU.
constexpr auto kPollInterval = std::chrono::microseconds(500);
// Serve draws no pre-integrated slabs: a trilinear sample and its gradient
// reach 2 voxels beyond a box (slice3d_ghost_voxels).
constexpr int kGhostVoxels = 2;

// The request of one frame: the view (its preset and opacity dropped: the
// transfer function travels whole), its quality and the transfer function.
std::string serve_request(const ViewState& state, const FrameQuality& quality, const TransferFunction& tf) {
  ViewState view = state;
  view.preset.clear();
  view.opacity.clear();
  return json{{"state", json::parse(to_json(view))},
              {"quality", {quality.image_divisor, quality.sample_factor, quality.coarse}},
              {"tf", to_json(tf)}}
      .dump();
}

void send_to_workers(const std::string& text, const Ranks& ranks) {
  for (int r = 1; r < ranks.size; ++r)
    MPI_Send(text.data(), int(text.size()), MPI_CHAR, r, kRequestTag, MPI_COMM_WORLD);
}

// The next request from rank 0, waited for without spinning.
std::string receive_request() {
  MPI_Status status;
  for (int arrived = 0;;) {
    MPI_Iprobe(0, kRequestTag, MPI_COMM_WORLD, &arrived, &status);
    if (arrived) break;
    std::this_thread::sleep_for(kPollInterval);
  }
  int length = 0;
  MPI_Get_count(&status, MPI_CHAR, &length);
  std::string text(size_t(length), '\0');
  MPI_Recv(text.data(), length, MPI_CHAR, 0, kRequestTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return text;
}

}  // namespace

// One level's share on this rank (the full volume or its coarse level):
// the level's geometry and brick ranges, its decomposition, and this rank's
// box with its ghost voxels.
struct RankFrames::Level {
  Volume geometry;
  BrickGrid grid;
  std::vector<BrickRange> ranges;
  Decomposition decomposition;
  BrickBox mine;
  std::shared_ptr<const Volume> samples;  // null: an empty box
  glm::ivec3 first{0};
  std::unique_ptr<Slice3dRenderer> renderer;
  std::string tf_json;                    // the renderer's transfer function
};

// A volume's levels on this rank; the coarse one only where the volume has one.
struct RankFrames::Part {
  Level fine;
  std::optional<Level> coarse;
};

namespace {

// The level of `geometry`'s boxes among the ranks: the decomposition of its
// bricks (every brick counts, so the boxes stay when the transfer function
// changes) and this rank's box.
void decompose_level(RankFrames::Level& level, const Volume& geometry, const Ranks& ranks) {
  level.geometry = volume_geometry(geometry);
  level.grid = make_brick_grid(geometry.dims, geometry.spacing, Slice3dOptions{}.brick_size);
  level.decomposition =
      decompose_bricks(level.grid, std::vector<uint8_t>(size_t(level.grid.count()), 1), {.ranks = ranks.size});
  level.mine = level.decomposition.rank_boxes[size_t(ranks.rank)];
}

// The full-resolution level: this rank's box of `volume`, and the whole's brick ranges.
RankFrames::Level fine_level(const Volume& volume, const Ranks& ranks) {
  RankFrames::Level level;
  decompose_level(level, volume, ranks);
  level.ranges = volume_brick_ranges(level.grid, volume);
  const VoxelRegion region = owned_region(level.grid, level.mine, kGhostVoxels);
  if (!region.empty()) level.samples = std::make_shared<const Volume>(copy_region(volume, region));
  level.first = region.first;
  return level;
}

// The coarse level (paging/coarse_level.h) of this rank's box: the level of
// the file's pyramid within coarse_level_dims where it has one (read whole,
// it is 1/factor^3 of the volume, then cut), else the box-filtered samples
// of this rank's coarse box alone (make_coarse_region), read from `volume`.
// Its decomposition is its own, so the boxes are whole coarse bricks; its
// brick ranges are this rank's: only its own bricks are drawn.
RankFrames::Level coarse_level(const Volume& volume, const std::string& path, const ReadParams& read, int factor,
                               const Ranks& ranks) {
  const glm::ivec3 dims = coarse_level_dims(volume.dims, factor);
  const int pyramid = is_chunked_path(path) && read.level == 0 ? pyramid_level_within(path, read, dims) : 0;
  std::optional<Volume> from_file;
  if (pyramid > 0) from_file = coarse_level_from_file(volume, path, read, {.factor = factor, .progress = {}});
  RankFrames::Level level;
  decompose_level(level, from_file ? volume_geometry(*from_file) : coarse_level_geometry(volume, dims), ranks);
  level.ranges = empty_brick_ranges(level.grid);
  const VoxelRegion region = owned_region(level.grid, level.mine, kGhostVoxels);
  if (region.empty()) return level;
  auto samples = std::make_shared<Volume>(
      from_file ? copy_region(*from_file, region)
                : make_coarse_region(volume, {.factor = factor, .progress = {}}, region.first, region.dims));
  add_to_brick_ranges(level.grid, *samples, region.first, level.ranges);
  level.samples = std::move(samples);
  level.first = region.first;
  return level;
}

}  // namespace

int served_coarse_factor(const VolumeStoreParams& volumes, const Volume& volume) {
  return volumes.coarse_factor == 0 ? coarse_level_factor(volume.dims) : volumes.coarse_factor;
}

RankFrames::RankFrames(const RankServeParams& params, const Ranks& ranks)
    : params_(params), ranks_(ranks), agreement_(ranks) {}

RankFrames::~RankFrames() {
  if (context_) context_->make_current_for_teardown();
  parts_.clear();
}

RankFrames::Part& RankFrames::part(int index, const std::shared_ptr<const Volume>& whole) {
  if (const auto found = parts_.find(index); found != parts_.end()) return *found->second;
  auto p = agreed(agreement_, [&] {
    if (index < 0 || index >= int(params_.volumes.paths.size())) throw Error(ErrorKind::bad_input, "volume: no such index");
    const std::string& path = params_.volumes.paths[size_t(index)];
    try {
      std::shared_ptr<const Volume> volume = whole;
      if (!volume)
        volume = std::make_shared<const Volume>(load_served_volume(path, params_.volumes.raw, params_.volumes.read));
      auto made = std::make_shared<Part>();
      made->fine = fine_level(*volume, ranks_);
      if (const int factor = served_coarse_factor(params_.volumes, *volume); factor > 1)
        made->coarse = coarse_level(*volume, path, params_.volumes.read, factor, ranks_);
      return made;
    } catch (const Error& e) {
      throw Error(e.kind, without_path(e.what(), path));  // it reaches the client
    }
  });
  auto owned = std::make_unique<Part>(std::move(*p));
  return *parts_.emplace(index, std::move(owned)).first->second;
}

Frame RankFrames::draw(const std::string& text, const std::shared_ptr<const Volume>& whole) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  // Step 1: the request, on every rank the same; its transfer function is
  // parsed only when it differs from the last one's.
  struct Request {
    ViewState state;
    FrameQuality quality;
    std::string tf_json;
  };
  const auto request = agreed(agreement_, [&] {
    const json j = json::parse(text);
    ServeLimits limits;
    limits.volume_count = int(params_.volumes.paths.size());
    limits.max_message_bytes = int64_t(text.size()) + 1;
    auto r = std::make_shared<Request>();
    r->state = parse_view_state(j.at("state").dump(), limits);
    r->quality.image_divisor = j.at("quality").at(0).get<double>();
    r->quality.sample_factor = j.at("quality").at(1).get<double>();
    r->quality.coarse = j.at("quality").at(2).get<bool>();
    r->tf_json = j.at("tf").get<std::string>();
    if (!tf_ || r->tf_json != tf_json_) {
      tf_.reset();
      tf_ = parse_transfer_function(r->tf_json, "rank 0's transfer function");
      tf_json_ = r->tf_json;
    }
    return r;
  });
  Part& p = part(request->state.volume, whole);
  // Every rank has the coarse level or none (the same file, the same rule),
  // so every rank draws the same level.
  const bool coarse = request->quality.coarse && p.coarse;
  Level& level = coarse ? *p.coarse : p.fine;

  // Step 2: this rank's box, drawn with the whole level's camera and lattice
  // (the coarse level's box is the volume's: the same camera, the sampling
  // of the full volume reduced by the quality, render/coarse_render.h).
  const FrameParams frame = *agreed(agreement_, [&] {
    auto f = std::make_shared<FrameParams>(view_frame_params(request->state, p.fine.geometry, request->quality));
    if (f->mode != RenderMode::slice3d) throw Error(ErrorKind::usage, "mode: lamina-mpi serve draws slice3d only");
    f->render.texture_budget_mb = params_.texture_budget_mb;
    f->render.owned_bricks = level.mine;
    return f;
  });
  const Camera camera = make_volume_camera(level.geometry, frame.camera);
  struct Drawn {
    Image colour, maximum;
    FrameStats stats;
  };
  const auto drawn = agreed(agreement_, [&] {
    auto d = std::make_shared<Drawn>();
    if (!level.samples) {
      d->colour = d->maximum = Image(camera.width, camera.height);
      return d;
    }
    if (!context_) context_ = create_offscreen_context(params_.backend);
    context_->make_current();
    try {
      if (!level.renderer) {
        level.renderer = std::make_unique<Slice3dRenderer>(*context_, Slice3dOptions{});
        level.renderer->share_volume_part({level.geometry, level.samples, level.first, level.ranges});
      }
      if (level.tf_json != request->tf_json) {
        level.renderer->set_transfer_function(coarse ? coarse_transfer_function(*tf_, p.fine.geometry) : *tf_);
        level.tf_json = request->tf_json;
      }
      d->stats = level.renderer->draw(camera, frame.render);
      context_->finish();
      d->colour = level.renderer->read_image();
      if (frame.render.mip) d->maximum = level.renderer->read_mip_maximum();
    } catch (...) {
      context_->release_current();
      throw;
    }
    // The render thread that drew may not be the one that tears down.
    context_->release_current();
    return d;
  });

  // Step 3: the composite, on rank 0.
  if (!compositor_) compositor_ = std::make_unique<IcetCompositor>(MPI_COMM_WORLD);
  const Camera volume_camera = camera_in_volume_frame(camera, level.geometry);
  const PixelRect covered = brick_count(level.mine) > 0
                                ? covered_pixels(volume_camera, brick_box_bounds(level.grid, level.mine))
                                : PixelRect{};
  Frame out;
  out.stats = drawn->stats;
  out.image = frame.render.mip
                  ? compositor_->composite_maximum(drawn->colour, drawn->maximum, covered)
                  : compositor_->composite_blend(drawn->colour, covered,
                                                 ranks_front_to_back(level.decomposition, level.grid,
                                                                     volume_camera.perspective, volume_camera.eye,
                                                                     volume_camera.forward));
  const double ms = std::chrono::duration<double, std::milli>(clock::now() - start).count();
  out.frame_ms = {ms, ms, ms};
  return out;
}

RankRenderer::RankRenderer(const RankServeParams& params, const Ranks& ranks)
    : params_(params), ranks_(ranks), frames_(params, ranks) {}

int RankRenderer::coarse_factor(int, const Volume& volume) const { return served_coarse_factor(params_.volumes, volume); }

Frame RankRenderer::render(const ViewState& state, const FrameQuality& quality, const std::shared_ptr<const Volume>& volume,
                           const TransferFunction& tf) {
  // What only rank 0 can refuse, before any rank is asked to draw.
  if (parse_render_mode(state.mode, "mode") != RenderMode::slice3d)
    throw Error(ErrorKind::usage, "mode: lamina-mpi serve draws slice3d only");
  if (tf.categorical) throw Error(ErrorKind::usage, "preset: a categorical transfer function reads every label; lamina-mpi has none");
  const std::string text = serve_request(state, quality, tf);
  send_to_workers(text, ranks_);
  return frames_.draw(text, volume);
}

void RankRenderer::stop() { send_to_workers(json{{"stop", true}}.dump(), ranks_); }

void serve_worker(const RankServeParams& params, const Ranks& ranks) {
  RankFrames frames(params, ranks);
  for (;;) {
    const std::string text = receive_request();
    const json message = json::parse(text, nullptr, false);
    if (message.is_object() && message.contains("stop")) return;
    try {
      frames.draw(text, nullptr);
    } catch (const Error&) {
      // Agreed on every rank; rank 0 gives it to the client.
    }
  }
}

}  // namespace lamina
