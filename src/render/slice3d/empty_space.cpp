// Empty space: which bricks the transfer function leaves empty, the boxes a
// frame draws (the brick tree), and the occupancy of bricks and cells the
// fragments' walk reads.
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

namespace {

// Whether two boxes share a part of positive volume, and the part they share.
bool overlap(const Box& a, const Box& b) { return glm::all(glm::lessThan(glm::max(a.min, b.min), glm::min(a.max, b.max))); }
Box intersection(const Box& a, const Box& b) { return {glm::max(a.min, b.min), glm::min(a.max, b.max)}; }

// Whether no value in `r` shows through the table. The GPU finds a value's
// table entry in float: at a value that falls on an entry it may blend in
// the next entry with a weight of rounding size, so the range is widened by
// half an entry before the query.
bool transparent(const OpacityPrefix& p, const BrickRange& r) {
  const double margin = 0.5 * p.range.width() / std::max<double>(double(p.nonzero_prefix.size()) - 2, 1.0);
  return is_transparent(p, r.lo - margin, r.hi + margin);
}

// One R8UI texel a block of a grid (BrickGrid::index), the block's empty
// reach from its flags (non-zero: drawn), in the buffer texture a TRIM walk
// reads: the walk leaps over the empty cube about an empty block.
void upload_block_reach(const BrickGrid& grid, const std::vector<uint8_t>& flags, Buffer& buffer, Texture& texture) {
  const std::vector<uint8_t> reach = empty_reach(grid, flags);
  if (!buffer) buffer = create_buffer();
  if (!texture) texture = create_texture();
  glBindBuffer(GL_TEXTURE_BUFFER, buffer.id());
  glBufferData(GL_TEXTURE_BUFFER, GLsizeiptr(reach.size()), reach.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_TEXTURE_BUFFER, 0);
  glBindTexture(GL_TEXTURE_BUFFER, texture.id());
  glTexBuffer(GL_TEXTURE_BUFFER, GL_R8UI, buffer.id());
  glBindTexture(GL_TEXTURE_BUFFER, 0);
}

}  // namespace

void bind_block_grid(const Program& p, int unit, const Texture& flags, const BrickGrid& grid,
                     const BlockGridUniforms& names) {
  glActiveTexture(GLenum(GL_TEXTURE0 + unit));
  glBindTexture(GL_TEXTURE_BUFFER, flags.id());
  set_uniform(p, names.flags, unit);
  set_uniform(p, names.scale, 1.0 / (double(grid.brick_size) * grid.spacing));
  glUniform3i(uniform_location(p, names.size), grid.bricks.x, grid.bricks.y, grid.bricks.z);
}

const std::vector<uint8_t>& Slice3dRenderer::classify_bricks(const BrickClassKey& key) {
  if (classified_for_ == key) return occupied_;
  // A post-classified sample at p shows only the values of p's brick; a
  // pre-integrated slab from p reaches into the next bricks along the ray and
  // integrates every value between its ends, so it is empty only when the
  // table is transparent over the whole range of the bricks it can reach.
  const OpacityPrefix prefix = make_opacity_prefix(transfer_.table());
  const std::vector<BrickRange> reached =
      key.preintegrated ? dilate_brick_ranges(grid_, ranges_, key.reach_lo, key.reach_hi) : std::vector<BrickRange>{};
  occupied_.assign(ranges_.size(), 0);
  for (size_t b = 0; b < ranges_.size(); ++b) {
    bool visible = !transparent(prefix, ranges_[b]);
    if (key.preintegrated) visible = visible || !transparent(preintegration_prefix_, reached[b]);
    occupied_[b] = visible ? 1 : 0;
  }
  classified_for_ = key;
  cells_uploaded_ = false;  // the cells follow the transfer function too
  return occupied_;
}

// BrickTreeParams::volume_cost for this frame: what an empty brick a leaf
// takes in costs (the occupied ones are in some leaf whatever the tree).
// Without trim_empty_bricks its samples are taken: a ray crosses it in
// brick_size * spv samples (spv: samples per voxel of the smallest spacing),
// and on llvmpipe a sample costs about 1/16 of a brick face's fragments;
// spv is rounded to a power of sqrt(2), so that a sampling rate that changes
// a little every frame rebuilds the tree only now and then. With it, the
// empty bricks at a run's ends cost a step of the walk that drops them,
// whatever the rate, and one step leaps over many. Both constants are tuned
// by bench_skipping's trimming benchmarks (docs/performance.md).
double Slice3dRenderer::leaf_volume_cost(const FramePlan& plan) const {
  constexpr double kTrimmedEmptyBrickCost = 0.05;
  constexpr double kSampleCostPerFragment = 1.0 / 16;
  if (trims()) return kTrimmedEmptyBrickCost;
  const double smallest = std::min({volume_.spacing.x, volume_.spacing.y, volume_.spacing.z});
  const double spv = std::exp2(std::round(2 * std::log2(smallest / plan.d)) / 2);
  return kSampleCostPerFragment * options_.brick_size * spv;
}

std::vector<Slice3dRenderer::DrawBox> Slice3dRenderer::visible_boxes(const FramePlan& plan, const RenderParams& params,
                                                                     FrameStats& stats) {
  stats.bricks_total = grid_.count();
  std::vector<DrawBox> boxes;
  if (partial_) {
    // The part must hold the owned bricks' (or box's) voxels and the ghosts around them.
    if (!params.owned_bricks && !params.owned_box)
      throw_gl("slice3d", "a part of a volume is drawn only with RenderParams::owned_bricks or owned_box");
    std::optional<std::pair<glm::ivec3, glm::ivec3>> needed;
    if (params.owned_bricks && brick_count(*params.owned_bricks) > 0)
      needed = {params.owned_bricks->lo * grid_.brick_size - ghost_, params.owned_bricks->hi * grid_.brick_size + ghost_};
    if (params.owned_box) {
      // Sample i sits at (i + 1/2) spacing; a point interpolates the samples
      // either side of it, and ghost_ - 1 more for gradients or the next plane.
      const glm::dvec3 lo = params.owned_box->min / volume_.spacing - 0.5, hi = params.owned_box->max / volume_.spacing - 0.5;
      needed = {glm::ivec3(glm::floor(lo + 1e-9)) - (ghost_ - 1), glm::ivec3(glm::ceil(hi - 1e-9)) + ghost_};
    }
    if (needed) {
      const glm::ivec3 lo = glm::max(needed->first, glm::ivec3(0)), hi = glm::min(needed->second, volume_.dims);
      if (glm::any(glm::lessThan(lo, source_first_)) || glm::any(glm::greaterThan(hi, source_first_ + source_->dims)))
        throw_gl("slice3d", "the part of the volume does not hold the owned samples and their ghost voxels");
    }
  }
  if (!plan.skip && !pool_ && !params.owned_bricks && !params.owned_box) {
    boxes.push_back({plan.frame.box});
    stats.bricks_drawn = grid_.count();
    return boxes;
  }
  std::vector<uint8_t> drawn(size_t(grid_.count()), 1);
  if (plan.skip) {
    BrickClassKey key{transfer_generation_, params.preintegrated};
    if (params.preintegrated) {
      // The signs each ray direction's components can take: the corner rays bound them.
      const Camera& camera = plan.camera;
      glm::dvec3 lo(INFINITY), hi(-INFINITY);
      const double h = camera.half_height, w = h * camera.aspect();
      for (int corner = 0; corner < 4; ++corner) {
        const glm::dvec3 dir = camera.perspective ? camera.forward + ((corner & 1) ? w : -w) * camera.right +
                                                        ((corner & 2) ? h : -h) * camera.up
                                                  : camera.forward;
        lo = glm::min(lo, dir);
        hi = glm::max(hi, dir);
      }
      key.reach_lo = glm::ivec3(glm::lessThan(lo, glm::dvec3(0.0))) * -1;
      key.reach_hi = glm::ivec3(glm::greaterThan(hi, glm::dvec3(0.0)));
    }
    drawn = classify_bricks(key);
  }
  // Bricks outside the frustum show nothing, in every mode; in distributed
  // rendering, neither do other ranks' bricks.
  for (int k = 0; k < grid_.bricks.z; ++k)
    for (int j = 0; j < grid_.bricks.y; ++j)
      for (int i = 0; i < grid_.bricks.x; ++i) {
        uint8_t& b = drawn[size_t(grid_.index(i, j, k))];
        if (b && params.owned_bricks && !contains(*params.owned_bricks, {i, j, k})) b = 0;
        const Box bounds = brick_box_bounds(grid_, {{i, j, k}, {i + 1, j + 1, k + 1}});
        if (b && params.owned_box && !overlap(bounds, *params.owned_box)) b = 0;
        if (b && !in_frustum(plan.frame.view_projection, bounds)) b = 0;
        stats.bricks_drawn += b;
      }
  const int per_page = pool_ ? pool_->layout().page_size() / grid_.brick_size : 0;
  const double volume_cost = leaf_volume_cost(plan);
  if (!tree_drawn_ || drawn != *tree_drawn_ || per_page != tree_params_.page_bricks ||
      volume_cost != tree_params_.volume_cost) {
    tree_params_.page_bricks = per_page;
    tree_params_.volume_cost = volume_cost;
    tree_ = build_brick_tree(grid_, drawn, tree_params_);
    tree_drawn_ = std::move(drawn);
    occupancy_uploaded_ = false;
    cells_uploaded_ = false;
  }
  // The walk steps in cells or in bricks (use_slice_program): only its grid is needed.
  if (trims_cells(plan, params)) {
    if (!cells_uploaded_) upload_cell_occupancy();
  } else if (trims() && !occupancy_uploaded_) {
    upload_occupancy();
  }
  for (const BrickBox& leaf : leaves_front_to_back(grid_, tree_, plan.layout.rays)) {
    DrawBox box{brick_box_bounds(grid_, leaf)};
    if (params.owned_box) {
      box.box = intersection(box.box, *params.owned_box);
      if (!overlap(box.box, box.box)) continue;
    }
    // PART moves a texel coordinate of the whole into the part itself.
    if (!part_exact()) box.texel_offset = glm::vec3(-source_first_);
    if (pool_) {
      const glm::ivec3 page = leaf.lo / per_page;
      box.page = pool_->layout().pages.index(page.x, page.y, page.z);
    }
    boxes.push_back(box);
  }
  return boxes;
}

// Whether fragments drop the empty bricks at their runs' ends: asked for,
// and the brick grid fits one buffer texture (any grid but one of more
// than GL_MAX_TEXTURE_BUFFER_SIZE bricks, 2^27 on llvmpipe).
bool Slice3dRenderer::trims() const {
  return options_.trim_empty_bricks && grid_.count() <= int64_t(context_.capabilities().max_texture_buffer_size);
}

// The drawn bricks the tree was built from, one texel a brick, for the
// shader's TRIM_EMPTY walk.
void Slice3dRenderer::upload_occupancy() {
  upload_block_reach(grid_, *tree_drawn_, occupancy_buffer_, occupancy_texture_);
  occupancy_uploaded_ = true;
  check_gl("uploading the bricks' occupancy");
}

// Whether the walk also trims in cells finer than bricks (trim_cell_size):
// where a cell spans 2 planes or more, in a volume held in one texture. A
// step of the walk costs a few samples' arithmetic, repaid where a cell
// spans 2 planes (bench_skipping's cell benchmarks). A paged volume would
// need the ranges of cells 64 to a brick, an eighth of an 8-bit volume's
// bytes.
bool Slice3dRenderer::trims_cells(const FramePlan& plan, const RenderParams& params) const {
  constexpr double kPlanesPerCell = 2;
  const int cell = options_.trim_cell_size;
  const double smallest = std::min({volume_.spacing.x, volume_.spacing.y, volume_.spacing.z});
  if (!trims() || !plan.skip || cell <= 0 || cell >= grid_.brick_size || grid_.brick_size % cell != 0 || partial_ ||
      pool_ || params.preintegrated || cell * smallest < kPlanesPerCell * plan.d)
    return false;
  const glm::ivec3 cells = (volume_.dims + cell - 1) / cell;
  return int64_t(cells.x) * cells.y * cells.z <= int64_t(context_.capabilities().max_texture_buffer_size);
}

// The cells that can show something and lie in a drawn brick of the tree,
// one texel a cell, for the shader's TRIM_CELLS walk.
void Slice3dRenderer::upload_cell_occupancy() {
  if (cell_ranges_.empty()) {
    cell_grid_ = make_brick_grid(volume_.dims, volume_.spacing, options_.trim_cell_size);
    cell_ranges_ = volume_brick_ranges(cell_grid_, *source_);
  }
  const OpacityPrefix prefix = make_opacity_prefix(transfer_.table());
  const int cell = cell_grid_.brick_size, brick = grid_.brick_size;
  std::vector<uint8_t> shows(cell_ranges_.size(), 0);
  for (int k = 0; k < cell_grid_.bricks.z; ++k)
    for (int j = 0; j < cell_grid_.bricks.y; ++j)
      for (int i = 0; i < cell_grid_.bricks.x; ++i) {
        if (!(*tree_drawn_)[size_t(grid_.index(i * cell / brick, j * cell / brick, k * cell / brick))]) continue;
        const int64_t c = cell_grid_.index(i, j, k);
        shows[size_t(c)] = transparent(prefix, cell_ranges_[size_t(c)]) ? 0 : 1;
      }
  upload_block_reach(cell_grid_, shows, cell_buffer_, cell_texture_);
  cells_uploaded_ = true;
  check_gl("uploading the cells' occupancy");
}

}  // namespace lamina
