#include "render/slice3d.h"

#include <algorithm>
#include <cmath>

#include "common/cpu.h"
#include "common/error.h"
#include "common/parallel.h"
#include "common/timing.h"
#include "geometry/slabs.h"
#include "paging/budget.h"
#include "paging/page_fill.h"
#include "paging/page_stream.h"
#include "render/mip_resolve.h"
#include "render/uniforms.h"
#include "transfer/opacity_correction.h"
#include "volume/gradient.h"

namespace lamina {

namespace {

// Entries of a pre-integration table: its memory is size^2, and 8-bit data
// needs no more than its 256 stored values; wider data is resampled to this.
constexpr int kPreintegrationTableSize = 1024;

// Texture coordinate of a data value x in a table of `size` entries over
// `range`: x * map.x + map.y puts entry e at (e + 0.5) / size.
glm::dvec2 table_coordinate_map(const ValueRange& range, int size) {
  const double width = range.width();
  const double scale = width > 0 ? (size - 1) / (width * size) : 0.0;
  return {scale, 0.5 / size - range.min * scale};
}

// One vertex of a slab polygon: its position, and the box and planes the
// fragment shader samples (shaders/slice3d.vert.glsl).
struct SlabVertex {
  glm::vec3 position;  // on the slab's first plane, volume frame
  glm::vec4 box_lo;    // the box's lower corner, the slab's first plane
  glm::vec4 box_hi;    // the box's upper corner, the slab's last plane
  glm::vec3 texel_offset;  // voxel to texel coordinate in the texture holding the box
};
static_assert(sizeof(SlabVertex) == 14 * sizeof(float), "the vertex array reads 3 + 4 + 4 + 3 packed floats");

// The slab polygons of one frame as triangles, slab by slab in drawing order.
struct SlabGeometry {
  std::vector<SlabVertex> vertices;
  std::vector<GLint> slab_start;     // first vertex of each slab of planes drawn, and the end
  std::vector<int64_t> slab_planes;  // planes in each of them
  std::vector<int64_t> slab_planes_drawn;  // of those, the run some box is drawn on (FrameStats::slices)
  std::vector<int64_t> slab_index;   // which slab of the lattice each is
  int64_t polygons = 0;
  int64_t polygon_vertices = 0;
  int64_t slabs() const { return int64_t(slab_start.size()) - 1; }
};

// How the slabs of a frame are cut and covered.
struct SlabLayout {
  int64_t planes_per_slab = 64;
  ViewRays rays;
  double pixel_size = 1;       // world units per pixel on the image plane (ortho) or at distance 1 (perspective)
  double outer_margin = 0;     // how far the boxes' faces on the volume's faces are moved out
};

// The slab [first, last] planes of the lattice, in drawing order.
std::pair<int64_t, int64_t> slab_planes(const SliceLattice& lattice, int64_t per_slab, int64_t i, int64_t slabs,
                                        bool front_to_back) {
  const int64_t s = front_to_back ? i : slabs - 1 - i;
  const int64_t first = lattice.first + s * per_slab;
  return {first, std::min(first + per_slab - 1, lattice.last)};
}

// Covers the planes [first, last] inside `box` with a margin of an eighth of
// a pixel at the slab's far plane (rasterisation is then conservative
// whatever the rounding of the polygon's vertices).
std::vector<glm::dvec3> cover_polygon(const Box& box, const SliceLattice& lattice, int64_t first, int64_t last,
                                      const SlabLayout& layout) {
  const double depth = layout.rays.perspective ? lattice.offset(last) - glm::dot(lattice.normal, layout.rays.eye) : 1.0;
  const double margin = std::max(layout.pixel_size * depth / 8.0, 2.0 * layout.outer_margin);
  return slab_cover_polygon(box, lattice, first, last, layout.rays, margin);
}

// Cuts the lattice into slabs and each slab into one polygon per box, boxes
// in the given (front-to-back) order, reversed when drawing back to front.
template <class Boxes>
SlabGeometry build_slabs(const Box& volume_box, const Boxes& boxes, const SliceLattice& lattice,
                         const SlabLayout& layout, bool front_to_back) {
  std::vector<std::pair<int64_t, int64_t>> ranges(boxes.size());
  for (size_t b = 0; b < boxes.size(); ++b) {
    double lo = 0, hi = 0;
    box_range_along(boxes[b].box, lattice.normal, lo, hi);
    ranges[b] = {int64_t(std::floor(lo / lattice.spacing)) - 1, int64_t(std::ceil(hi / lattice.spacing)) + 1};
  }
  const int64_t per_slab = std::max<int64_t>(layout.planes_per_slab, 1);
  const int64_t slabs = (lattice.count() + per_slab - 1) / per_slab;
  std::vector<std::vector<SlabVertex>> slab_vertices(size_t(std::max<int64_t>(slabs, 0)));
  std::vector<int64_t> polygons(slab_vertices.size(), 0), corners(slab_vertices.size(), 0);
  // The planes some box of the slab is drawn on: [drawn_lo, drawn_hi].
  std::vector<int64_t> drawn_lo(slab_vertices.size(), INT64_MAX), drawn_hi(slab_vertices.size(), INT64_MIN);
  parallel_for(0, slabs, [&](int64_t i) {
    const auto [first, last] = slab_planes(lattice, per_slab, i, slabs, front_to_back);
    for (size_t n = 0; n < boxes.size(); ++n) {
      const size_t b = front_to_back ? n : boxes.size() - 1 - n;
      const int64_t lo = std::max(first, ranges[b].first), hi = std::min(last, ranges[b].second);
      if (lo > hi) continue;
      const std::vector<glm::dvec3> polygon = cover_polygon(boxes[b].box, lattice, lo, hi, layout);
      if (polygon.empty()) continue;
      // A box face on the volume's face moves out, so samples on the volume's faces are inside some box.
      glm::dvec3 box_lo = boxes[b].box.min, box_hi = boxes[b].box.max;
      for (int a = 0; a < 3; ++a) {
        if (box_lo[a] <= volume_box.min[a]) box_lo[a] = volume_box.min[a] - layout.outer_margin;
        if (box_hi[a] >= volume_box.max[a]) box_hi[a] = volume_box.max[a] + layout.outer_margin;
      }
      // Plane indices are exact in a float up to 2^24, far beyond kMaxSlicesAcrossDiagonal.
      const glm::vec4 vlo{glm::vec3(box_lo), float(lo)}, vhi{glm::vec3(box_hi), float(hi)};
      std::vector<SlabVertex>& out = slab_vertices[size_t(i)];
      for (size_t v = 1; v + 1 < polygon.size(); ++v)
        for (const glm::dvec3& p : {polygon[0], polygon[v], polygon[v + 1]})
          out.push_back({glm::vec3(p), vlo, vhi, boxes[b].texel_offset});
      ++polygons[size_t(i)];
      corners[size_t(i)] += int64_t(polygon.size());
      drawn_lo[size_t(i)] = std::min(drawn_lo[size_t(i)], lo);
      drawn_hi[size_t(i)] = std::max(drawn_hi[size_t(i)], hi);
    }
  }, 0, 1);
  SlabGeometry geometry;
  size_t total = 0;
  for (const auto& v : slab_vertices) total += v.size();
  geometry.vertices.reserve(total);
  for (int64_t i = 0; i < slabs; ++i) {
    const std::vector<SlabVertex>& v = slab_vertices[size_t(i)];
    if (v.empty()) continue;
    geometry.slab_start.push_back(GLint(geometry.vertices.size()));
    const auto [first, last] = slab_planes(lattice, per_slab, i, slabs, front_to_back);
    geometry.slab_planes.push_back(last - first + 1);
    geometry.slab_planes_drawn.push_back(drawn_hi[size_t(i)] - drawn_lo[size_t(i)] + 1);
    geometry.slab_index.push_back(front_to_back ? i : slabs - 1 - i);
    geometry.vertices.insert(geometry.vertices.end(), v.begin(), v.end());
    geometry.polygons += polygons[size_t(i)];
    geometry.polygon_vertices += corners[size_t(i)];
  }
  geometry.slab_start.push_back(GLint(geometry.vertices.size()));
  return geometry;
}

// Whether any point of `box` can be inside the view frustum: false when all
// eight corners lie outside one clip plane (-w <= x, y, z <= w).
bool in_frustum(const glm::dmat4& view_projection, const Box& box) {
  glm::dvec4 clip[8];
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 p((c & 1) ? box.max.x : box.min.x, (c & 2) ? box.max.y : box.min.y,
                       (c & 4) ? box.max.z : box.min.z);
    clip[c] = view_projection * glm::dvec4(p, 1.0);
  }
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-1.0, 1.0}) {
      bool all_outside = true;
      for (const glm::dvec4& q : clip) all_outside = all_outside && side * q[axis] > q.w;
      if (all_outside) return false;
    }
  return true;
}

// Window coordinates of a volume-frame point (w > 0: in front of the eye).
glm::dvec2 to_window(const glm::dmat4& view_projection, const glm::dvec3& p, int width, int height) {
  const glm::dvec4 c = view_projection * glm::dvec4(p, 1.0);
  return {(c.x / c.w * 0.5 + 0.5) * width, (c.y / c.w * 0.5 + 0.5) * height};
}

// Area of a convex window-space polygon inside [0, width] x [0, height]
// (Sutherland-Hodgman against the four sides, then the shoelace formula).
double area_in_viewport(std::vector<glm::dvec2> polygon, int width, int height) {
  for (int side = 0; side < 4 && !polygon.empty(); ++side) {
    const int axis = side / 2;
    const double limit = side % 2 ? double(axis ? height : width) : 0.0;
    auto inside = [&](const glm::dvec2& p) { return side % 2 ? p[axis] <= limit : p[axis] >= limit; };
    std::vector<glm::dvec2> out;
    for (size_t i = 0; i < polygon.size(); ++i) {
      const glm::dvec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
      if (inside(a)) out.push_back(a);
      if (inside(a) != inside(b)) out.push_back(a + (b - a) * ((limit - a[axis]) / (b[axis] - a[axis])));
    }
    polygon = std::move(out);
  }
  double twice = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const glm::dvec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    twice += a.x * b.y - a.y * b.x;
  }
  return 0.5 * std::abs(twice);
}

// The samples a frame without skipping or termination takes: the whole
// box's cross-section with every plane, in pixels inside the viewport
// (exact but for the pixels on the polygons' edges).
double unskipped_samples(const SliceFrame& frame, int width, int height) {
  double total = 0;
  for (int64_t k = frame.lattice.first; k <= frame.lattice.last; ++k) {
    std::vector<glm::dvec2> window;
    for (const glm::dvec3& p : slice_polygon(frame.box, frame.lattice.plane(k)))
      window.push_back(to_window(frame.view_projection, p, width, height));
    total += area_in_viewport(std::move(window), width, height);
  }
  return total;
}

// The window rectangle (x, y, width, height) holding the box's projection.
glm::ivec4 box_scissor(const SliceFrame& frame, int width, int height) {
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 p((c & 1) ? frame.box.max.x : 0.0, (c & 2) ? frame.box.max.y : 0.0,
                       (c & 4) ? frame.box.max.z : 0.0);
    const glm::dvec4 clip = frame.view_projection * glm::dvec4(p, 1.0);
    if (clip.w <= 0) return {0, 0, width, height};  // a corner behind the eye: the whole viewport
    const glm::dvec2 w = to_window(frame.view_projection, p, width, height);
    lo = glm::min(lo, w);
    hi = glm::max(hi, w);
  }
  const glm::ivec2 a = glm::clamp(glm::ivec2(glm::floor(lo)), glm::ivec2(0), glm::ivec2(width, height));
  const glm::ivec2 b = glm::clamp(glm::ivec2(glm::ceil(hi)), glm::ivec2(0), glm::ivec2(width, height));
  return {a.x, a.y, b.x - a.x, b.y - a.y};
}

}  // namespace

Slice3dRenderer::QueryPool::~QueryPool() {
  if (!ids.empty()) glDeleteQueries(GLsizei(ids.size()), ids.data());
}

GLuint Slice3dRenderer::QueryPool::at(size_t i) {
  while (ids.size() <= i) {
    GLuint id = 0;
    glGenQueries(1, &id);
    ids.push_back(id);
  }
  return ids[i];
}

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
  if (v.voxels.size() != size_t(v.voxel_count()) * voxel_size(v.type))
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

void Slice3dRenderer::update_corrected_table(double sample_distance) {
  const std::pair<int, double> key{transfer_generation_, sample_distance};
  if (corrected_for_ == key) return;
  const bool categorical = transfer_.transfer_function().categorical;
  // Read without filtering where the table has kNearestRefine or more
  // entries per transfer-table step: llvmpipe's linear filter of the table
  // was 12-17% of an orthographic frame, and an entry then stands for values
  // at most 1/32 of a step away (a step is one 8-bit value, or at most a
  // quarter of the transfer function's narrowest feature:
  // transfer_table_size), which moved no bench point's RMSE against the
  // reference by more than 1e-6 (README: Speed). A table too long for that
  // (wide data with fine features) is filtered.
  constexpr int kNearestRefine = 16;
  CorrectedTableParams cp;
  cp.length = sample_distance;
  cp.refine = categorical ? 1 : 2 * kNearestRefine;
  cp.max_size = context_.capabilities().max_texture_size;
  const CorrectedTable table = make_corrected_table(transfer_.table(), cp);
  const bool nearest = categorical || table.refine >= kNearestRefine;
  if (!corrected_texture_) corrected_texture_ = create_texture();
  glBindTexture(GL_TEXTURE_1D, corrected_texture_.id());
  set_texture_sampling(GL_TEXTURE_1D, nearest ? GL_NEAREST : GL_LINEAR);
  glTexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, table.size(), 0, GL_RGBA, GL_FLOAT, table.entries.data());
  glBindTexture(GL_TEXTURE_1D, 0);
  check_gl("uploading the opacity-corrected transfer table");
  corrected_map_ = table_coordinate_map(table.range, table.size());
  corrected_for_ = key;
}

void Slice3dRenderer::update_preintegration(double sample_distance) {
  const std::pair<int, double> key{transfer_generation_, sample_distance};
  if (preintegrated_for_ == key) return;
  const TransferTable& table = transfer_.table();
  // The source table changes only with the transfer function; the slab table with the distance too.
  if (!preintegrated_for_ || preintegrated_for_->first != transfer_generation_) {
    preintegration_source_ = table.size() <= 256 ? table
                                                 : make_transfer_table(transfer_.transfer_function(), table.range,
                                                                       kPreintegrationTableSize, table.unit_distance);
    preintegration_prefix_ = make_opacity_prefix(preintegration_source_);
  }
  const PreintegrationTable slabs = make_preintegration_table(preintegration_source_, sample_distance);
  if (!preintegration_texture_) preintegration_texture_ = create_texture();
  glBindTexture(GL_TEXTURE_2D, preintegration_texture_.id());
  set_texture_sampling(GL_TEXTURE_2D, GL_LINEAR);
  // entries[back * size + front]: rows are the back scalar (texture y), columns the front (x).
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, slabs.size, slabs.size, 0, GL_RGBA, GL_FLOAT, slabs.entries.data());
  glBindTexture(GL_TEXTURE_2D, 0);
  check_gl("uploading the pre-integration table");
  preintegrated_for_ = key;
  ++preintegration_builds_;
}

namespace {

// Whether no value in `r` shows through the table. The GPU finds a value's
// table entry in float: at a value that falls on an entry it may blend in
// the next entry with a weight of rounding size, so the range is widened by
// half an entry before the query.
bool transparent(const OpacityPrefix& p, const BrickRange& r) {
  const double margin = 0.5 * p.range.width() / std::max<double>(double(p.nonzero_prefix.size()) - 2, 1.0);
  return is_transparent(p, r.lo - margin, r.hi + margin);
}

}  // namespace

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

// What one frame draws, planned before any GL call.
struct Slice3dRenderer::FramePlan {
  Camera camera;             // in the volume's frame
  double d = 0;              // sample distance
  SliceFrame frame;
  int width = 0;
  int height = 0;
  bool front_to_back = false;  // early termination: "under" front to back, else "over" back to front
  bool fetch_termination = false;  // front to back through framebuffer fetch (TerminationTest)
  bool skip = false;           // empty-space skipping
  double widest = 1;           // 1 / cos of the widest ray's angle to the view
  int64_t texture_budget = 0;  // bytes the volume's textures may take
  SlabLayout layout;
};

// A box drawn: a leaf of the brick tree (or the whole volume), inside one page when paged.
struct Slice3dRenderer::DrawBox {
  Box box;
  int64_t page = -1;             // -1: the one-texture path
  glm::vec3 texel_offset{0.0f};  // the page's slot in the pool (page_layout.h)
};

FrameStats Slice3dRenderer::draw(const Camera& world_camera, const RenderParams& params) {
  if (!source_ || !transfer_.ready()) throw_gl("slice3d", "draw() before set_volume() and set_transfer_function()");
  if (params.shading && params.mip) throw_usage("shading", "cannot be combined with mip");
  if (params.preintegrated && params.mip) throw_usage("preintegrated", "cannot be combined with mip");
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

namespace {

double frame_sample_distance(const Volume& volume, const Camera& volume_camera, const RenderParams& params) {
  return resolve_sample_distance(volume.local_box(), volume.spacing, volume_camera.forward,
                                 SamplingRequest{params.slices, params.sample_distance});
}

// 1 / cos of the widest ray's angle to the view direction.
double widest_ray(const Camera& camera) {
  return camera.perspective ? std::sqrt(1 + camera.half_height * camera.half_height * (1 + camera.aspect() * camera.aspect()))
                            : 1.0;
}

int ghost_voxels(const glm::dvec3& spacing, double d, double widest, const RenderParams& params) {
  const double smallest = std::min({spacing.x, spacing.y, spacing.z});
  int ghost = params.shading ? 2 : 1;
  if (params.preintegrated) ghost = std::max(ghost, int(std::floor(d * widest / smallest + 0.5)) + 1);
  return ghost;
}

}  // namespace

int slice3d_ghost_voxels(const Volume& volume, const Camera& world_camera, const RenderParams& params) {
  const Camera camera = camera_in_volume_frame(world_camera, volume);
  return ghost_voxels(volume.spacing, frame_sample_distance(volume, camera, params), widest_ray(camera), params);
}

Slice3dRenderer::FramePlan Slice3dRenderer::plan_frame(const Camera& world_camera, const RenderParams& params) const {
  FramePlan plan;
  plan.camera = camera_in_volume_frame(world_camera, volume_);
  const Camera& camera = plan.camera;
  plan.d = frame_sample_distance(volume_, camera, params);
  plan.frame = plan_slice_frame(volume_, world_camera, camera.forward, plan.d);
  plan.width = world_camera.width;
  plan.height = world_camera.height;
  plan.front_to_back = params.early_termination && !params.mip;
  plan.fetch_termination = plan.front_to_back && fetch_termination_;
  // A pre-integrated slab reaches d / cos(theta) beyond its plane; skipping
  // looks one brick ahead, so it needs the slab to fit in a brick.
  plan.widest = widest_ray(camera);
  const double smallest = std::min({volume_.spacing.x, volume_.spacing.y, volume_.spacing.z});
  const double brick_side = options_.brick_size * smallest;
  plan.skip = params.skip_empty_space && !params.mip && (!params.preintegrated || plan.d * plan.widest <= brick_side);
  const Camera& c = plan.frame.camera;
  // A fragment that knows its pixel's opacity needs no slab boundaries to stop at.
  plan.layout.planes_per_slab =
      plan.fetch_termination ? std::max<int64_t>(plan.frame.lattice.count(), 1) : options_.planes_per_slab;
  plan.layout.rays = ViewRays{plan.frame.lattice.normal, c.perspective, c.eye};
  plan.layout.pixel_size = 2 * std::max(c.half_height / plan.height, c.half_height * c.aspect() / plan.width);
  plan.layout.outer_margin = 1e-3 * smallest;
  plan.texture_budget = texture_budget(params);
  return plan;
}

// Orthographic frames composite their interior samples from the table
// corrected for d; a perspective ray's stretch d / cos(theta) varies per pixel.
bool Slice3dRenderer::uses_corrected_table(const FramePlan& plan, const RenderParams& params) const {
  // The refined table is read nearest, which would move a jump (transfer_table.h).
  return !plan.frame.camera.perspective && !params.mip && !params.preintegrated && !transfer_.has_jumps();
}

int64_t Slice3dRenderer::texture_budget(const RenderParams& params) const {
  return texture_budget_bytes(
      {params.texture_budget_mb, gl_free_texture_memory_kb(), physical_memory_bytes(), params.host_memory_mb});
}

// A part in a texture of 16- or 32-bit texels (8-bit data as floats
// included), in one texture, filters through the PART shader variant
// (shaders/slice3d.frag.glsl, texture_point), whose texture has power-of-two
// sides; R8 textures filter with 8-bit weights, which the QUANTISE variant
// already makes the same in a texture of any size.
bool Slice3dRenderer::part_exact() const { return partial_ && texture_texel_bytes() > 1; }

// Sets texel_storage_ for this frame's textures; a change drops the textures held.
void Slice3dRenderer::choose_texel_format(int64_t budget) {
  TexelStorage storage = TexelStorage::native;
  switch (options_.texel_format) {
    case TexelFormat::automatic: {
      // Decided on the whole volume (a part's renderer holds its geometry),
      // so that every rank of a distributed frame decides as one process does.
      const Capabilities& caps = context_.capabilities();
      const TexelStorage wide = host_cpu_is_intel() ? TexelStorage::r32f : TexelStorage::r16;
      const int64_t wide_bytes = volume_.voxel_count() * int64_t(volume_texel_format(volume_, wide).texture_texel_bytes);
      if (caps.software_rasteriser && context_.paths().software_texels && options_.paging != Paging::always &&
          glm::all(glm::lessThanEqual(volume_.dims, glm::ivec3(caps.max_3d_texture_size))) &&
          wide_bytes <= std::min(kWidenedTextureBytes, budget))
        storage = wide;
      break;
    }
    case TexelFormat::native: break;
    case TexelFormat::r16: storage = TexelStorage::r16; break;
    case TexelFormat::float32: storage = TexelStorage::r32f; break;
  }
  if (storage == texel_storage_) return;
  volume_texture_.reset();
  pool_.reset();
  texel_storage_ = storage;
}

int64_t Slice3dRenderer::texture_texel_bytes() const {
  return int64_t(volume_texel_format(volume_, texel_storage_).texture_texel_bytes);
}

glm::ivec3 Slice3dRenderer::texture_dims() const {
  if (!part_exact()) return source_->dims;
  glm::ivec3 d(1);
  for (int a = 0; a < 3; ++a)
    while (d[a] < source_->dims[a]) d[a] *= 2;
  return d;
}

bool Slice3dRenderer::fits_one_texture(int64_t budget) const {
  if (options_.paging == Paging::always) return false;
  const int limit = context_.capabilities().max_3d_texture_size;
  const glm::ivec3 d = texture_dims();
  if (glm::any(glm::greaterThan(d, glm::ivec3(limit)))) return false;
  return int64_t(d.x) * d.y * d.z * texture_texel_bytes() <= budget;
}

void Slice3dRenderer::choose_texel_axes(const FramePlan& plan) {
  TexelAxes axes = kVolumeOrder;
  // R8 filters with 8-bit weights and rounds between its lerps, so their
  // order could move a value by an 8-bit step: it keeps the volume's order.
  const bool float_weights = volume_texel_format(volume_, texel_storage_).internal_format != GL_R8;
  if (options_.view_aligned_texture && context_.capabilities().software_rasteriser &&
      context_.paths().software_texels && float_weights)
    axes = view_aligned_axes(plan.frame.lattice.normal * glm::dvec3(volume_.dims) / plan.frame.box.extent(), texel_axes_);
  if (axes == texel_axes_) return;
  volume_texture_.reset();
  texel_axes_ = axes;
}

void Slice3dRenderer::prepare_textures(const FramePlan& plan, const RenderParams& params) {
  choose_texel_format(plan.texture_budget);
  if (params.preintegrated) update_preintegration(plan.d);
  if (uses_corrected_table(plan, params)) update_corrected_table(plan.d);
  ghost_ = ghost_voxels(volume_.spacing, plan.d, plan.widest, params);
  if (fits_one_texture(plan.texture_budget)) {
    pool_.reset();
    choose_texel_axes(plan);
    upload_texture_layers(INFINITY, std::chrono::steady_clock::now());
    return;
  }
  volume_texture_.reset();
  const int ghost = ghost_;
  if (pool_ && pool_->layout().ghost >= ghost) return;
  pool_.reset();
  PageLayoutParams lp;
  lp.page_size = (std::max(options_.page_size, 1) + options_.brick_size - 1) / options_.brick_size * options_.brick_size;
  lp.ghost = ghost;
  lp.max_texture_side = context_.capabilities().max_3d_texture_size;
  const int64_t side = lp.page_size + 2 * ghost;
  const int64_t slot_bytes = side * side * side * texture_texel_bytes();
  lp.max_slots = std::max<int64_t>(plan.texture_budget / slot_bytes, 1);
  if (options_.max_pages > 0) lp.max_slots = std::min(lp.max_slots, options_.max_pages);
  // A driver may refuse one texture that large though the budget allows it
  // (llvmpipe stops near 2 GiB, its tiles' padding included): fewer slots
  // until it takes them; the frame streams through a smaller pool.
  while (true) {
    try {
      pool_.emplace(volume_, make_page_layout(volume_.dims, volume_.spacing, lp), texel_storage_);
      return;
    } catch (const Error& e) {
      const int64_t slots = make_page_layout(volume_.dims, volume_.spacing, lp).capacity();
      if (e.kind != ErrorKind::gl || slots <= 1) throw;
      lp.max_slots = slots * 3 / 4;
    }
  }
}

// Allocates the one texture and fills its layers until all are or the budget is spent.
void Slice3dRenderer::upload_texture_layers(double budget_ms, std::chrono::steady_clock::time_point start) {
  if (!volume_texture_) {
    volume_texture_ =
        allocate_volume_texture(*source_, context_.capabilities(), texture_dims(), texel_storage_, texel_axes_);
    uploaded_layers_ = 0;
  }
  // At least one chunk a step, so any budget makes progress.
  const int chunk = upload_chunk_layers(*source_, texel_axes_[2]), layers = volume_texture_->layers();
  for (bool first = true; uploaded_layers_ < layers && (first || milliseconds_since(start) < budget_ms); first = false) {
    const int end = std::min(layers, uploaded_layers_ + chunk);
    upload_volume_layers(*source_, *volume_texture_, uploaded_layers_, end);
    uploaded_layers_ = end;
  }
}

double Slice3dRenderer::upload_step(const Camera& world_camera, const RenderParams& params, double budget_ms) {
  if (!source_ || !transfer_.ready())
    throw_gl("slice3d", "upload_step() before set_volume() and set_transfer_function()");
  const auto start = std::chrono::steady_clock::now();
  context_.make_current();
  const FramePlan plan = plan_frame(world_camera, params);
  choose_texel_format(plan.texture_budget);
  if (fits_one_texture(plan.texture_budget)) {
    pool_.reset();
    choose_texel_axes(plan);
    upload_texture_layers(budget_ms, start);
    return double(uploaded_layers_) / double(std::max(volume_texture_->layers(), 1));
  }
  prepare_textures(plan, params);
  return upload_visible_pages(plan, params, budget_ms, start);
}

// The frame's distinct pages in drawing order, as many as the pool holds:
// those resident are kept for this step, the others uploaded while the
// budget lasts (one at least). The fraction of them resident afterwards.
double Slice3dRenderer::upload_visible_pages(const FramePlan& plan, const RenderParams& params, double budget_ms,
                                             std::chrono::steady_clock::time_point start) {
  FrameStats stats;
  const std::vector<DrawBox> boxes = visible_boxes(plan, params, stats);
  std::vector<uint8_t> seen(size_t(pool_->layout().pages.count()), 0);
  const int64_t capacity = pool_->layout().capacity();
  int64_t wanted = 0, resident = 0;
  const int64_t uploads = pool_->uploads;
  ++page_stamp_;
  for (const DrawBox& box : boxes) {
    if (seen[size_t(box.page)] || wanted == capacity) continue;
    seen[size_t(box.page)] = 1;
    ++wanted;
    if (pool_->holds(box.page) || pool_->uploads == uploads || milliseconds_since(start) < budget_ms) {
      pool_->place(*source_, box.page, page_stamp_);
      ++resident;
    }
  }
  return wanted == 0 ? 1.0 : double(resident) / double(wanted);
}

// BrickTreeParams::volume_cost for this frame: what an empty brick a leaf
// takes in costs (the occupied ones are in some leaf whatever the tree).
// Without trim_empty_bricks its samples are taken: a ray crosses it in
// brick_size * spv samples (spv: samples per voxel of the smallest spacing),
// and on llvmpipe a sample costs about 1/16 of a brick face's fragments
// (1/12, 1/16, 1/24 and 1/32 alternated on the engine, head and aneurism at
// 0.25-2 spv); spv is rounded to a power of sqrt(2), so that a sampling rate
// that changes a little every frame rebuilds the tree only now and then.
// With it, the empty bricks at a run's ends cost a step of the walk that
// drops them, whatever the rate, and one step leaps over many: the constant
// kTrimmedEmptyBrickCost was the fastest of 0, 0.02, 0.05, 0.1, 0.15, 0.3
// and 0.6 (engine, head and aneurism at 0.75 and 2 spv; the aneurism's 143
// boxes became 35, its fragments 167 k -> 116 k: README: Speed).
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
    // The part must hold the owned bricks' voxels and the ghosts around them.
    if (!params.owned_bricks) throw_gl("slice3d", "a part of a volume is drawn only with RenderParams::owned_bricks");
    const BrickBox& owned = *params.owned_bricks;
    if (brick_count(owned) > 0) {
      const glm::ivec3 lo = glm::max(owned.lo * grid_.brick_size - ghost_, glm::ivec3(0));
      const glm::ivec3 hi = glm::min(owned.hi * grid_.brick_size + ghost_, volume_.dims);
      if (glm::any(glm::lessThan(lo, source_first_)) || glm::any(glm::greaterThan(hi, source_first_ + source_->dims)))
        throw_gl("slice3d", "the part of the volume does not hold the owned bricks and their ghost voxels");
    }
  }
  if (!plan.skip && !pool_ && !params.owned_bricks) {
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
        if (b && !in_frustum(plan.frame.view_projection, brick_box_bounds(grid_, {{i, j, k}, {i + 1, j + 1, k + 1}})))
          b = 0;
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

namespace {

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

// The uniforms of one grid a TRIM walk steps through: its flags, the scale
// from the volume frame to block coordinates, its size.
struct BlockGridUniforms {
  const char* flags;
  const char* scale;
  const char* size;
};
void bind_block_grid(const Program& p, int unit, const Texture& flags, const BrickGrid& grid,
                     const BlockGridUniforms& names) {
  glActiveTexture(GLenum(GL_TEXTURE0 + unit));
  glBindTexture(GL_TEXTURE_BUFFER, flags.id());
  set_uniform(p, names.flags, unit);
  set_uniform(p, names.scale, 1.0 / (double(grid.brick_size) * grid.spacing));
  glUniform3i(uniform_location(p, names.size), grid.bricks.x, grid.bricks.y, grid.bricks.z);
}

}  // namespace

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
// step of the walk costs a few samples' arithmetic: with 4-voxel cells the
// aneurism's frames took 0.95 / 0.93 / 0.91 / 0.84x the time at 0.5 / 0.75
// / 1 / 2 samples per voxel (README: Speed). A paged volume would need the
// ranges of cells 64 to a brick, an eighth of an 8-bit volume's bytes.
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

void Slice3dRenderer::place_pages(std::vector<DrawBox>& run, FrameStats& stats) {
  if (!pool_) return;
  const int64_t uploads = pool_->uploads;
  ++page_stamp_;
  // The run's resident pages are claimed first, so that filling its missing
  // ones recycles only slots the run does not use: in drawing order, with a
  // frame larger than the pool, least-recently-used recycling would evict
  // each page just before the run reaches it, and every frame would upload
  // nearly all of its pages again.
  for (const DrawBox& box : run)
    if (pool_->holds(box.page)) pool_->place(*source_, box.page, page_stamp_, source_first_);
  for (DrawBox& box : run) {
    const int64_t slot = pool_->place(*source_, box.page, page_stamp_, source_first_);
    if (slot < 0) throw_gl("slice3d", "a run of boxes needs more pages than the pool holds");
    box.texel_offset = glm::vec3(pool_->layout().texel_offset(box.page, slot));
  }
  stats.pages_uploaded += pool_->uploads - uploads;
}

void Slice3dRenderer::begin_compositing(const FramePlan& plan, const RenderParams& params) {
  const Capabilities& caps = context_.capabilities();
  queries_ = 0;
  const int64_t per_slab = std::max<int64_t>(plan.layout.planes_per_slab, 1);
  slab_planes_drawn_.assign(size_t(std::max<int64_t>((plan.frame.lattice.count() + per_slab - 1) / per_slab, 0)), 0);
  if (params.count_samples) {
    if (!caps.at_least(4, 3)) throw_gl("slice3d", "counting samples needs GL 4.3 (shader storage buffers)");
    if (!sample_counter_) sample_counter_ = create_buffer();
    const GLuint zero = 0;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, sample_counter_.id());
    glBufferData(GL_SHADER_STORAGE_BUFFER, sizeof(zero), &zero, GL_DYNAMIC_READ);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, sample_counter_.id());
    check_gl("setting up the sample counter");
  }
  if (params.mip) {
    maximum_.begin_frame(caps, plan.width, plan.height, FramebufferFormat::rgba32f);
    return;
  }
  target_.begin_frame(caps, plan.width, plan.height, params.framebuffer);
  if (plan.front_to_back && !plan.fetch_termination) bind_termination_target(plan.width, plan.height);
}

void Slice3dRenderer::draw_run(const FramePlan& plan, const RenderParams& params, const std::vector<DrawBox>& run,
                               bool last_run, FrameStats& stats) {
  const SlabGeometry geometry = build_slabs(plan.frame.box, run, plan.frame.lattice, plan.layout, plan.front_to_back);
  for (size_t g = 0; g < geometry.slab_index.size(); ++g)
    slab_planes_drawn_[size_t(geometry.slab_index[g])] = geometry.slab_planes_drawn[g];
  stats.slab_polygons += geometry.polygons;
  stats.polygon_vertices += geometry.polygon_vertices;
  stats.triangles += int64_t(geometry.vertices.size() / 3);
  const GLsizei vertices = GLsizei(geometry.vertices.size());
  if (vertices == 0) return;
  stream_vertices(vertex_buffer_, vertex_buffer_bytes_, geometry.vertices.data(),
                  GLsizeiptr(geometry.vertices.size() * sizeof(SlabVertex)));
  check_gl("uploading the slice polygons");
  auto draw_range = [&](GLint first, GLsizei count) {
    glBindVertexArray(slice_vertices_.id());
    glBeginQuery(GL_SAMPLES_PASSED, samples_passed_.at(queries_++));
    glDrawArrays(GL_TRIANGLES, first, count);
    glEndQuery(GL_SAMPLES_PASSED);
    ++stats.draw_calls;
  };
  use_slice_program(plan, params);
  glEnable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
  if (params.mip) {
    glBindFramebuffer(GL_FRAMEBUFFER, maximum_.framebuffer());
    glViewport(0, 0, plan.width, plan.height);
    glBlendEquation(GL_MAX);
    draw_range(0, vertices);
  } else if (!plan.front_to_back || plan.fetch_termination) {
    glBindFramebuffer(GL_FRAMEBUFFER, target_.framebuffer());
    glViewport(0, 0, plan.width, plan.height);
    if (plan.fetch_termination) {
      // The shader composites "under" the pixel it reads (FETCH_TERMINATION), so nothing is blended.
      glDisable(GL_BLEND);
    } else {
      // Premultiplied back to front: C = C_src + (1 - A_src) C_dst, likewise A.
      glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    }
    draw_range(0, vertices);
  } else {
    const glm::ivec4 scissor = box_scissor(plan.frame, plan.width, plan.height);
    // A marking pass after every termination_interval planes (whole slabs) and after each run but the last.
    const int64_t slabs = geometry.slabs();
    for (int64_t first = 0; first < slabs;) {
      int64_t last = first, planes = 0;
      while (last < slabs && (planes == 0 || planes + geometry.slab_planes[size_t(last)] <= options_.termination_interval))
        planes += geometry.slab_planes[size_t(last++)];
      use_slice_program(plan, params);
      glBindFramebuffer(GL_FRAMEBUFFER, composite_framebuffer_.id());
      // Premultiplied front to back ("under"): C = C_dst + (1 - A_dst) C_src, likewise A.
      glEnable(GL_BLEND);
      glBlendEquation(GL_FUNC_ADD);
      glBlendFunc(GL_ONE_MINUS_DST_ALPHA, GL_ONE);
      glEnable(GL_DEPTH_TEST);
      glDepthFunc(GL_LESS);
      glDepthMask(GL_FALSE);
      draw_range(geometry.slab_start[size_t(first)],
                 geometry.slab_start[size_t(last)] - geometry.slab_start[size_t(first)]);
      if (last < slabs || !last_run) {
        mark_terminated_pixels(scissor);
        ++stats.draw_calls;
      }
      first = last;
    }
    glDisable(GL_DEPTH_TEST);
    glDepthMask(GL_TRUE);
  }
  glDisable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
}

void Slice3dRenderer::finish_compositing(const FramePlan& plan, const RenderParams& params, FrameStats& stats) {
  if (params.mip) {
    target_.begin_frame(context_.capabilities(), plan.width, plan.height, params.framebuffer);
    draw_mip_resolve(programs_.get({"fullscreen.vert.glsl", "mip_resolve.frag.glsl", transfer_.shader_defines()}), maximum_.color_texture(),
                     transfer_, no_vertices_);
    ++stats.draw_calls;
  }
  glBindVertexArray(0);
  for (GLenum unit : {GL_TEXTURE3, GL_TEXTURE2, GL_TEXTURE1, GL_TEXTURE0}) {
    glActiveTexture(unit);
    glBindTexture(GL_TEXTURE_3D, 0);
    glBindTexture(GL_TEXTURE_2D, 0);
    glBindTexture(GL_TEXTURE_1D, 0);
  }
  glUseProgram(0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("drawing slice3d");
}

void Slice3dRenderer::read_counters(const FramePlan& plan, const RenderParams& params, FrameStats& stats) {
  for (int64_t planes : slab_planes_drawn_) stats.slices += planes;
  if (pool_) {
    stats.texture_bytes = pool_->texture_bytes();
    stats.pages_resident = pool_->resident();
  } else {
    const glm::ivec3 d = volume_texture_->dims;
    stats.texture_bytes = int64_t(d.x) * d.y * d.z * texture_texel_bytes();
  }
  int64_t shaded = 0;
  for (size_t q = 0; q < queries_; ++q) {
    GLint64 passed = 0;
    glGetQueryObjecti64v(samples_passed_.at(q), GL_QUERY_RESULT, &passed);
    shaded += passed;
  }
  stats.fragments_shaded = shaded;
  if (params.count_samples) {
    GLuint taken = 0;
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, sample_counter_.id());
    glGetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, sizeof(taken), &taken);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, 0);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    check_gl("reading the sample counter");
    stats.samples = int64_t(taken);
    if (plan.skip || plan.front_to_back || pool_)
      stats.samples_skipped = std::max<int64_t>(
          0, int64_t(std::llround(unskipped_samples(plan.frame, plan.width, plan.height))) - stats.samples);
  }
}

void Slice3dRenderer::use_slice_program(const FramePlan& plan, const RenderParams& params) {
  const GLenum format = pool_ ? pool_->internal_format() : volume_texture_->internal_format;
  std::vector<std::string> defines = transfer_.shader_defines();
  if (params.mip) defines.push_back("MIP");
  if (params.shading) defines.push_back("SHADING");
  if (params.preintegrated) defines.push_back("PREINTEGRATED");
  if (params.count_samples) defines.push_back("COUNT_SAMPLES");
  if (format == GL_R8) defines.push_back("QUANTISE");
  const bool part = part_exact() && !pool_;
  if (part) defines.push_back("PART");
  const bool terminate = params.early_termination && !params.mip;
  if (terminate) defines.push_back("TERMINATE");
  if (plan.fetch_termination) defines.push_back("FETCH_TERMINATION");
  const bool corrected = uses_corrected_table(plan, params);
  if (corrected) defines.push_back("CORRECTED_TABLE");
  // Only skipping frames (never MIP's) have empty bricks in their boxes.
  const bool trim = trims() && plan.skip;
  if (trim) defines.push_back("TRIM_EMPTY");
  const bool trim_cells = trim && trims_cells(plan, params);
  if (trim_cells) defines.push_back("TRIM_CELLS");
  if (!pool_ && volume_texture_->axes != kVolumeOrder) {
    const char* letters = "xyz";
    const TexelAxes axes = volume_texture_->axes;
    defines.push_back(std::string("TEXEL_AXES ") + letters[axes[0]] + letters[axes[1]] + letters[axes[2]]);
  }
  const Program& p = programs_.get({"slice3d.vert.glsl", "slice3d.frag.glsl", defines});
  glUseProgram(p.id());
  const SliceFrame& frame = plan.frame;
  const Camera& c = frame.camera;
  // Image-plane offsets per pixel: half extents h (tan of half the field of
  // view for perspective) and h * aspect, across height and width pixels.
  const double h = c.half_height, w = h * c.aspect();
  const glm::dvec3 texels = pool_ ? glm::dvec3(pool_->layout().pool_texels()) : glm::dvec3(volume_texture_->dims);
  set_uniform(p, "u_view_projection", frame.view_projection);
  set_uniform(p, "u_extent", frame.box.extent());
  set_uniform(p, "u_voxels_per_unit", glm::dvec3(volume_.dims) / frame.box.extent());
  set_uniform(p, "u_inverse_texels", 1.0 / texels);
  if (part) {
    set_uniform(p, "u_whole_texels", glm::dvec3(volume_.dims));
    set_uniform(p, "u_inverse_whole_texels", 1.0 / glm::dvec3(volume_.dims));
    set_uniform(p, "u_part_first", glm::dvec3(source_first_));
  }
  set_uniform(p, "u_eye", c.eye);
  set_uniform(p, "u_forward", c.forward);
  set_uniform(p, "u_pixel_origin", -w * c.right - h * c.up);
  set_uniform(p, "u_pixel_right", c.right * (2 * w / c.width));
  set_uniform(p, "u_pixel_up", c.up * (2 * h / c.height));
  set_uniform(p, "u_normal", frame.lattice.normal);
  set_uniform(p, "u_perspective", c.perspective ? 1 : 0);
  set_uniform(p, "u_sample_distance", float(plan.d));
  set_uniform(p, "u_first_plane", float(frame.lattice.first));
  set_uniform(p, "u_last_plane", float(frame.lattice.last));
  const glm::dvec2 value_map = pool_ ? glm::dvec2(pool_->value_scale(), pool_->value_offset())
                                     : glm::dvec2(volume_texture_->value_scale, volume_texture_->value_offset);
  set_uniform(p, "u_value_map", value_map);
  set_uniform(p, "u_table_map", transfer_.coordinate_map());
  if (terminate) set_uniform(p, "u_terminal_opacity", float(1.0 - kTerminationEpsilon));
  set_uniform(p, "u_volume", 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_3D, pool_ ? pool_->values().id() : volume_texture_->texture.id());
  // Labels are sampled from the nearest voxel, so two labels never blend
  // into a value between them (the reference does the same).
  set_texture_sampling(GL_TEXTURE_3D, transfer_.transfer_function().categorical ? GL_NEAREST : GL_LINEAR);
  transfer_.bind(p, 1);
  if (params.shading) {
    const ShadingParams& s = params.shading_params;
    set_uniform(p, "u_inverse_2h", 0.5 / volume_.spacing);
    set_uniform(p, "u_voxels", glm::dvec3(volume_.dims));
    set_uniform(p, "u_gradient_threshold", float(gradient_threshold_));
    set_uniform(p, "u_shading", glm::dvec4(s.ambient, s.diffuse, s.specular, s.shininess));
  }
  if (corrected) {
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_1D, corrected_texture_.id());
    set_uniform(p, "u_corrected", 2);
    // Texel to data value to table coordinate, in one step.
    set_uniform(p, "u_corrected_map", glm::dvec2(value_map.x * corrected_map_.x,
                                                 value_map.y * corrected_map_.x + corrected_map_.y));
  }
  if (params.preintegrated) {
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, preintegration_texture_.id());
    set_uniform(p, "u_preintegrated", 3);
    set_uniform(p, "u_segment_map", table_coordinate_map(preintegration_source_.range, preintegration_source_.size()));
  }
  if (trim_cells)
    bind_block_grid(p, 5, cell_texture_, cell_grid_, {"u_cells", "u_cell_scale", "u_cell_grid"});
  else if (trim)
    bind_block_grid(p, 4, occupancy_texture_, grid_, {"u_occupancy", "u_brick_scale", "u_bricks"});
  glActiveTexture(GL_TEXTURE0);
  glDisable(GL_CULL_FACE);
  glBindVertexArray(slice_vertices_.id());
}

void Slice3dRenderer::bind_termination_target(int width, int height) {
  if (!depth_ || width != depth_width_ || height != depth_height_) {
    mark_framebuffer_.reset();
    composite_framebuffer_.reset();
    depth_ = create_texture();
    glBindTexture(GL_TEXTURE_2D, depth_.id());
    set_texture_sampling(GL_TEXTURE_2D, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, width, height, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    glBindTexture(GL_TEXTURE_2D, 0);
    GLuint ids[2] = {0, 0};
    glGenFramebuffers(2, ids);
    composite_framebuffer_ = Framebuffer(ids[0]);
    mark_framebuffer_ = Framebuffer(ids[1]);
    glBindFramebuffer(GL_FRAMEBUFFER, mark_framebuffer_.id());
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth_.id(), 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw_gl("early ray termination", "the depth-only framebuffer is incomplete");
    depth_width_ = width;
    depth_height_ = height;
    check_gl("allocating the early-termination depth buffer");
  }
  // The colour target may have been reallocated since (format or size): attach it every frame.
  glBindFramebuffer(GL_FRAMEBUFFER, composite_framebuffer_.id());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target_.color_texture(), 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth_.id(), 0);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw_gl("early ray termination", "the colour and depth framebuffer is incomplete");
  glViewport(0, 0, width, height);
  glDepthMask(GL_TRUE);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
}

void Slice3dRenderer::mark_terminated_pixels(const glm::ivec4& scissor) {
  const Program& p = programs_.get({"fullscreen.vert.glsl", "slice3d_terminate.frag.glsl", {}});
  glBindFramebuffer(GL_FRAMEBUFFER, mark_framebuffer_.id());
  glUseProgram(p.id());
  set_uniform(p, "u_accumulated", 0);
  set_uniform(p, "u_terminal_opacity", float(1.0 - kTerminationEpsilon));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, target_.color_texture());
  glDisable(GL_BLEND);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_ALWAYS);
  glDepthMask(GL_TRUE);
  glEnable(GL_SCISSOR_TEST);
  glScissor(scissor.x, scissor.y, scissor.z, scissor.w);
  glBindVertexArray(no_vertices_.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDisable(GL_SCISSOR_TEST);
  glBindTexture(GL_TEXTURE_2D, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, composite_framebuffer_.id());
}

Image Slice3dRenderer::read_image() {
  context_.make_current();
  return target_.read_image();
}

Image Slice3dRenderer::read_mip_maximum() {
  context_.make_current();
  return maximum_.read_image();
}

}  // namespace lamina
