#include "lamina/render/slice3d/frame_plan.h"

#include <algorithm>
#include <cmath>

#include "lamina/common/cpu.h"
#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/common/timing.h"
#include "lamina/geometry/screen_rect.h"
#include "lamina/geometry/slabs.h"
#include "lamina/paging/budget.h"
#include "lamina/paging/page_fill.h"
#include "lamina/paging/page_stream.h"
#include "lamina/render/mip_resolve.h"
#include "lamina/render/uniforms.h"
#include "lamina/transfer/opacity_correction.h"
#include "lamina/volume/gradient.h"

namespace lamina {

Slice3dRenderer::Slice3dRenderer(Context& context, const Slice3dOptions& options)
    : context_(context), options_(options) {
  options_.brick_size = std::max(options_.brick_size, 1);
  options_.planes_per_slab = std::max(options_.planes_per_slab, 1);
  options_.termination_interval = std::max(options_.termination_interval, 1);
  context_.make_current();
  const Capabilities& caps = context_.capabilities();
  if (options_.termination_test == TerminationTest::framebuffer_fetch && !caps.framebuffer_fetch)
    throw_usage("termination_test", "framebuffer_fetch needs GL_EXT_shader_framebuffer_fetch, which " +
                                        context_.gl_renderer() + " does not have");
  fetch_termination_ = options_.termination_test == TerminationTest::framebuffer_fetch ||
                       (options_.termination_test == TerminationTest::automatic && caps.framebuffer_fetch);
  shader_filtering_ = context_.shader_filtering();
  vertex_buffer_ = create_buffer();
  slice_vertices_ = create_interleaved_vertex_array(vertex_buffer_, {3, 4, 4, 3});
  no_vertices_ = create_vertex_array();
  check_gl("setting up slice3d");
}

// The members' GL objects are deleted after this body, with the context current.
Slice3dRenderer::~Slice3dRenderer() {
  context_.make_current_for_teardown();
}

void Slice3dRenderer::set_volume(const Volume& volume) {
  share_volume(std::make_shared<const Volume>(volume));
  source_is_copy_ = true;
}

void Slice3dRenderer::share_volume(std::shared_ptr<const Volume> volume, std::vector<BrickRange> ranges) {
  if (!volume) throw_gl("slice3d", "share_volume() without a volume");
  const Volume& v = *volume;
  if (!v.chunks && v.voxels.size() != size_t(v.voxel_count()) * voxel_size(v.type))
    throw_bad_input(v.source, "voxel buffer does not match its dimensions");
  context_.make_current();
  source_ = std::move(volume);
  source_is_copy_ = false;
  partial_ = false;
  source_first_ = glm::ivec3(0);
  grid_ = brick_grid(v);
  if (!ranges.empty() && ranges.size() != size_t(grid_.count()))
    throw_usage("ranges", "holds " + std::to_string(ranges.size()) + " brick ranges, the volume has " +
                              std::to_string(grid_.count()) + " bricks");
  ranges_ = ranges.empty() ? volume_brick_ranges(grid_, v) : std::move(ranges);
  adopt_geometry(v);
}

void Slice3dRenderer::share_volume_with_progress(std::shared_ptr<const Volume> volume, const ProgressFn& progress) {
  if (!volume) throw_gl("slice3d", "share_volume() without a volume");
  std::vector<BrickRange> ranges = volume_brick_ranges(brick_grid(*volume), *volume, progress);
  share_volume(std::move(volume), std::move(ranges));
}

void Slice3dRenderer::share_volume_part(VolumePart part) {
  if (!part.samples) throw_gl("slice3d", "share_volume_part() without samples");
  const Volume& s = *part.samples;
  const Volume& whole = part.geometry;
  if (s.voxels.size() != size_t(s.voxel_count()) * voxel_size(s.type))
    throw_bad_input(s.source, "voxel buffer does not match its dimensions");
  if (s.type != whole.type || glm::any(glm::lessThan(part.first, glm::ivec3(0))) ||
      glm::any(glm::greaterThan(part.first + s.dims, whole.dims)))
    throw_bad_input(whole.source, "the part of the volume is not inside it or holds another type");
  const BrickGrid grid = brick_grid(whole);
  if (part.ranges.size() != size_t(grid.count()))
    throw_gl("slice3d", "the part's brick ranges do not match the volume's brick grid");
  context_.make_current();
  source_ = std::move(part.samples);
  source_is_copy_ = false;
  partial_ = true;
  source_first_ = part.first;
  grid_ = grid;
  ranges_ = std::move(part.ranges);
  adopt_geometry(whole);
}

// What follows the volume's geometry and value range: the textures are made
// on the first frame, when the budget and the mode are known.
void Slice3dRenderer::adopt_geometry(const Volume& v) {
  volume_ = volume_geometry(v);
  volume_texture_.reset();
  pool_.reset();
  classified_for_.reset();
  tree_drawn_.reset();
  cell_ranges_.clear();
  gradient_threshold_ = gradient_threshold(v);
  std::optional<TransferFunction> tf;
  if (transfer_.ready()) tf = transfer_.transfer_function();
  transfer_.invalidate();
  ++transfer_generation_;  // the range and d0 follow the volume
  if (tf) transfer_.update(*tf, volume_, context_.capabilities());
}

void Slice3dRenderer::set_transfer_function(const TransferFunction& tf) {
  if (!source_) throw_gl("slice3d", "set_transfer_function() before set_volume()");
  context_.make_current();
  if (transfer_.update(tf, volume_, context_.capabilities())) ++transfer_generation_;
}

FrameStats Slice3dRenderer::draw(const Camera& world_camera, const RenderParams& params) {
  if (!source_ || !transfer_.ready()) throw_gl("slice3d", "draw() before set_volume() and set_transfer_function()");
  check_render_params(RenderMode::slice3d, params);
  if (params.preintegrated && transfer_.transfer_function().categorical)
    throw_usage("preintegrated", "assumes values vary linearly between samples; labels of a categorical transfer function do not");
  context_.make_current();

  const FramePlan plan = plan_frame(world_camera, params);
  prepare_textures(plan, params);
  FrameStats stats;
  stats.sample_distance = plan.d;
  std::vector<DrawBox> boxes = visible_boxes(plan, params, stats);
  // One run of boxes, unless the visible pages do not fit the pool.
  std::vector<size_t> runs{0, boxes.size()};
  if (pool_) {
    std::vector<int64_t> pages(boxes.size());
    for (size_t b = 0; b < boxes.size(); ++b) pages[b] = boxes[b].page;
    runs = cut_page_runs(pages, pool_->layout().capacity());
  }
  begin_compositing(plan, params);
  const size_t count = runs.size() - 1;
  for (size_t n = 0; n < count; ++n) {
    // Runs in visibility order; back to front takes them from the back.
    const size_t r = plan.front_to_back || params.mip ? n : count - 1 - n;
    std::vector<DrawBox> run(boxes.begin() + ptrdiff_t(runs[r]), boxes.begin() + ptrdiff_t(runs[r + 1]));
    place_pages(run, stats);
    draw_run(plan, params, run, n + 1 == count, stats);
  }
  stats.page_runs = pool_ ? int64_t(count) : 0;
  finish_compositing(plan, params, stats);
  read_counters(plan, params, stats);
  return stats;
}

}  // namespace lamina
