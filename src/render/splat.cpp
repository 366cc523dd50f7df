#include "lamina/render/splat.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

#include "lamina/common/error.h"
#include "lamina/geometry/screen_rect.h"
#include "lamina/geometry/slicing.h"
#include "lamina/render/transfer_texture.h"
#include "lamina/render/uniforms.h"

namespace lamina {

// The two ways of splatting a sheet's kernels (splat_sheet) and the limits that choose between them.
struct SheetSplatting {
  const Program* points = nullptr;
  const Program* quads = nullptr;
  const Program* occlusion = nullptr;   // builds the occlusion map; null: no early splat elimination
  int tile = 0;                         // the occlusion map's tile, pixels
  double sprite_reach = 0;   // half the larger screen extent of a kernel's support, world units
  double max_point_size = 1;
  glm::ivec2 max_viewport{0};
};

namespace {

// The integrated-kernel table's resolution: the sheets' parts telescope to
// the whole footprint whatever it is, so it only sets how smooth a slab is.
constexpr int kTableRadial = 128;
constexpr int kTableDepth = 256;
// Kernels are sorted into buckets of this fraction of the sheet thickness
// (and, without sheets, by their exact depth within a bucket).
constexpr int kBucketsPerSheet = 4;
// Half a block's support: its voxels' kernels reach 1.5 voxels from its centre.
constexpr double kBlockSupport = 1.5;
// Early splat elimination stops where a cut would span more than 2 x 2 tiles of this many pixels.
constexpr int kLargestTile = 64;

// The instanced attributes of the bound vertex array read `instances` from its `first` kernel on.
void point_gaussian_instances(const Buffer& instances, GLsizeiptr first) {
  glBindBuffer(GL_ARRAY_BUFFER, instances.id());
  const GLsizei stride = sizeof(Splat);
  const auto at = [&](size_t member) { return reinterpret_cast<const void*>(first * stride + GLsizeiptr(member)); };
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, at(offsetof(Splat, position)));
  glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, stride, at(offsetof(Splat, extinction)));
  glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride, at(offsetof(Splat, color)));
}

void point_field_blocks(const Buffer& instances, GLsizeiptr first) {
  glBindBuffer(GL_ARRAY_BUFFER, instances.id());
  const GLsizei stride = sizeof(FieldBlock);
  const auto at = [&](size_t member) { return reinterpret_cast<const void*>(first * stride + GLsizeiptr(member)); };
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, at(offsetof(FieldBlock, origin)));
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, stride, at(offsetof(FieldBlock, values)));
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride, at(offsetof(FieldBlock, values) + sizeof(glm::vec4)));
}

// The pixels of `bounds` (where the sheet is drawn) that the cuts of blocks
// [first, last) may cover in a sheet of camera c, `scale` pixels per world
// unit: each block's centre (`block_xy`, camera X and Y from the eye) +- the
// support's reach, as splat_field.vert.glsl places the cut, and two pixels
// more for the sprite's rounding and the float arithmetic. A sprite's
// fragments past its cut add exactly 0, so a sheet holds non-zero values
// only in this rectangle.
glm::ivec4 sheet_rect(const Camera& c, const std::vector<glm::vec2>& block_xy, size_t first, size_t last,
                      double scale, const glm::dvec2& reach, const glm::ivec4& bounds) {
  if (last <= first) return glm::ivec4(0);
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  for (size_t i = first; i < last; ++i) {
    lo = glm::min(lo, glm::dvec2(block_xy[i]));
    hi = glm::max(hi, glm::dvec2(block_xy[i]));
  }
  const glm::dvec2 centre(0.5 * c.width, 0.5 * c.height);
  const glm::dvec2 p0 = centre + scale * (lo - reach) - 2.0, p1 = centre + scale * (hi + reach) + 2.0;
  const glm::ivec2 a(std::floor(p0.x), std::floor(p0.y)), b(std::ceil(p1.x), std::ceil(p1.y));
  return rect_intersection({a, b - a}, bounds);
}

// A kernel list in depth order: buckets of `bucket` world units of depth
// z = dot(forward, p) on the plane lattice, farthest first.
struct DepthBuckets {
  double bucket = 0;
  int64_t lo = INT64_MAX, hi = INT64_MIN;   // bucket indices; lo > hi: no kernel
  std::vector<size_t> start;                // start[q]: the first kernel of bucket hi - q

  bool empty() const { return lo > hi; }
  // The first kernel of the buckets holding depths up to z.
  size_t first_at(double z) const {
    const int64_t b = std::clamp(int64_t(std::floor(z / bucket)), lo - 1, hi);
    return start[size_t(hi - b)];
  }
};

// Counting sort of `kernels` into `sorted` by depth(kernel), farthest bucket
// first; kernels at depths up to `nearest` are left out.
template <class Kernel, class Depth>
DepthBuckets sort_by_depth(const std::vector<Kernel>& kernels, std::vector<Kernel>& sorted, Depth depth,
                           double nearest, double bucket) {
  DepthBuckets b;
  b.bucket = bucket;
  std::vector<int64_t> key(kernels.size());
  for (size_t i = 0; i < kernels.size(); ++i) {
    const double z = depth(kernels[i]);
    if (z <= nearest) {
      key[i] = INT64_MIN;
      continue;
    }
    key[i] = int64_t(std::floor(z / bucket));
    b.lo = std::min(b.lo, key[i]);
    b.hi = std::max(b.hi, key[i]);
  }
  sorted.clear();
  if (b.empty()) return b;
  b.start.assign(size_t(b.hi - b.lo + 2), 0);
  for (int64_t k : key)
    if (k != INT64_MIN) ++b.start[size_t(b.hi - k) + 1];
  for (size_t q = 1; q < b.start.size(); ++q) b.start[q] += b.start[q - 1];
  sorted.resize(b.start.back());
  std::vector<size_t> next(b.start.begin(), b.start.end() - 1);
  for (size_t i = 0; i < kernels.size(); ++i)
    if (key[i] != INT64_MIN) sorted[next[size_t(b.hi - key[i])]++] = kernels[i];
  return b;
}

// A point at window position (x, y) and camera depth Z, in the volume frame:
// origin + x dx + y dy with the three vectors affine in Z (orthographic: the
// pixel's ray is parallel to forward; perspective: it leaves the eye).
struct WindowMap {
  glm::dvec3 origin, dx, dy;
};
WindowMap plane_at_depth(const Camera& c, double z) {
  const double focal = 0.5 * c.height / c.half_height;
  const glm::dvec3 to_pixel_x = c.right / focal, to_pixel_y = c.up / focal;
  const glm::dvec3 corner = -0.5 * c.width * to_pixel_x - 0.5 * c.height * to_pixel_y;
  if (c.perspective) return {c.eye + z * (c.forward + corner), z * to_pixel_x, z * to_pixel_y};
  return {c.eye + corner + z * c.forward, to_pixel_x, to_pixel_y};
}

// The uniforms of the sheet compositing program that hold for the whole frame.
void set_composite_uniforms(const Program& p, const Camera& c, const Box& box, double d,
                            const TransferTexture& transfer) {
  glUseProgram(p.id());
  set_uniform(p, "u_table_map", transfer.coordinate_map());
  set_uniform(p, "u_d", d);
  set_uniform(p, "u_near", c.perspective ? 0.0 : -1e30);
  set_uniform(p, "u_box_min", box.min);
  set_uniform(p, "u_box_max", box.max);
  // The ray P(Z) = A + Z B: A is the plane at depth 0, B its change per unit of depth.
  const WindowMap at0 = plane_at_depth(c, 0), at1 = plane_at_depth(c, 1);
  const glm::vec3 a[3] = {glm::vec3(at0.origin), glm::vec3(at0.dx), glm::vec3(at0.dy)};
  const glm::vec3 b[3] = {glm::vec3(at1.origin - at0.origin), glm::vec3(at1.dx - at0.dx), glm::vec3(at1.dy - at0.dy)};
  glUniform3fv(uniform_location(p, "u_ray_a"), 3, &a[0].x);
  glUniform3fv(uniform_location(p, "u_ray_b"), 3, &b[0].x);
}

}  // namespace

SplatRenderer::SplatRenderer(Context& context, const SplatParams& params) : context_(context), params_(params) {
  context_.make_current();
  const KernelTable table = make_kernel_table(kTableRadial, kTableDepth);
  kernel_table_ = create_texture();
  glBindTexture(GL_TEXTURE_2D, kernel_table_.id());
  set_texture_sampling(GL_TEXTURE_2D, GL_LINEAR);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, table.radial, table.depth, 0, GL_RED, GL_FLOAT, table.values.data());
  glBindTexture(GL_TEXTURE_2D, 0);

  instances_ = create_buffer();
  quads_ = create_vertex_array();
  field_points_ = create_vertex_array();
  field_quads_ = create_vertex_array();
  no_vertices_ = create_vertex_array();
  // Gaussians: instanced quads; trilinear kernels: one point each, or instanced quads.
  for (const VertexArray* a : {&quads_, &field_points_, &field_quads_}) {
    glBindVertexArray(a->id());
    for (GLuint i = 0; i < 3; ++i) {
      glEnableVertexAttribArray(i);
      if (a != &field_points_) glVertexAttribDivisor(i, 1);
    }
    if (a == &quads_)
      point_gaussian_instances(instances_, 0);
    else
      point_field_blocks(instances_, 0);
  }
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  check_gl("setting up splat");
}

// The members' GL objects are deleted after this body, with the context current.
SplatRenderer::~SplatRenderer() {
  context_.make_current_for_teardown();
}

void SplatRenderer::set_volume(const Volume& volume) {
  if (volume.voxels.size() != size_t(volume.voxel_count()) * voxel_size(volume.type))
    throw_bad_input(volume.source, "voxel buffer does not match its dimensions");
  values_ = data_values(volume);
  volume_ = volume;
  volume_.voxels = {};
  transfer_.invalidate();
  if (tf_) classify_kernels();
}

void SplatRenderer::set_transfer_function(const TransferFunction& tf) {
  if (values_.empty()) throw_gl("splat", "set_transfer_function() before set_volume()");
  // Its footprints blend neighbouring voxels' colours; labels must not be.
  if (tf.categorical) throw_usage("mode", "splat cannot classify labels (categorical transfer function): use slice3d or reference");
  if (tf_ && same_transfer_function(*tf_, tf)) return;
  tf_ = tf;
  classify_kernels();
}

void SplatRenderer::classify_kernels() {
  context_.make_current();
  table_ = make_transfer_table(*tf_, volume_);
  if (params_.sheet_buffers) {
    transfer_.update(*tf_, volume_, context_.capabilities());
    field_ = field_blocks(volume_, values_, table_);
    field_kernels_ = block_kernels(volume_, field_);
  } else {
    splats_ = classify_splats(volume_, values_, table_);
  }
}

FrameStats SplatRenderer::draw(const Camera& world_camera, const RenderParams& params) {
  if (values_.empty() || !tf_) throw_gl("splat", "draw() before set_volume() and set_transfer_function()");
  check_render_params(RenderMode::splat, params);
  context_.make_current();

  const Camera c = camera_in_volume_frame(world_camera, volume_);
  FrameStats stats;
  stats.sample_distance = resolve_sample_distance(volume_.local_box(), volume_.spacing, c.forward,
                                                  SamplingRequest{params.slices, params.sample_distance});
  const Capabilities& caps = context_.capabilities();
  // Both targets first: allocating one unbinds the active texture unit.
  if (params_.sheet_buffers)
    for (RenderTarget& sheet : sheets_) sheet.begin_frame(caps, c.width, c.height, FramebufferFormat::rgba32f);
  target_.begin_frame(caps, c.width, c.height, params.framebuffer);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
  if (params_.sheet_buffers)
    draw_sheets(c, stats.sample_distance, params.early_termination, stats);
  else
    draw_whole_kernels(c, stats.sample_distance, stats);
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glDisable(GL_BLEND);
  glDisable(GL_PROGRAM_POINT_SIZE);
  glDisable(GL_SCISSOR_TEST);
  glUseProgram(0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("drawing splat");
  return stats;
}

void SplatRenderer::draw_whole_kernels(const Camera& c, double d, FrameStats& stats) {
  // The kernel's covariance in camera axes (right, up, forward): W S W^T.
  const glm::dmat3 to_camera = glm::transpose(glm::dmat3(c.right, c.up, c.forward));
  glm::dmat3 spread(0.0);
  for (int a = 0; a < 3; ++a) spread[a][a] = std::pow(kSplatSigma * volume_.spacing[a], 2);
  const glm::dmat3 covariance = to_camera * spread * glm::transpose(to_camera);
  // How far a kernel reaches in depth: the ellipsoid's extent along the view.
  const double reach = kSplatRadius * std::sqrt(covariance[2][2]);
  const double nearest = c.perspective ? glm::dot(c.forward, c.eye) + reach + 1e-2 * d : -INFINITY;
  const glm::vec3 forward(c.forward);
  const auto depth = [&](const Splat& s) { return double(glm::dot(forward, s.position)); };
  const DepthBuckets buckets = sort_by_depth(splats_, sorted_, depth, nearest, d / kBucketsPerSheet);
  // Composited whole, kernels need their exact order: farthest centre first.
  for (size_t q = 0; q + 1 < buckets.start.size(); ++q)
    std::sort(sorted_.begin() + ptrdiff_t(buckets.start[q]), sorted_.begin() + ptrdiff_t(buckets.start[q + 1]),
              [&](const Splat& a, const Splat& b) { return depth(a) > depth(b); });
  stats.splats = int64_t(sorted_.size());
  if (sorted_.empty()) return;
  stream_vertices(instances_, instance_bytes_, sorted_.data(), GLsizeiptr(sorted_.size() * sizeof(Splat)));

  std::vector<std::string> defines;
  if (c.perspective) defines.push_back("PERSPECTIVE");
  const Program& splat = programs_.get({"splat.vert.glsl", "splat.frag.glsl", defines});
  // Pixels per world unit (orthographic) or per unit of X / Z (perspective).
  const double focal = 0.5 * c.height / c.half_height;
  const double R = kSplatRadius;
  const double voxel_volume = volume_.spacing.x * volume_.spacing.y * volume_.spacing.z;
  glUseProgram(splat.id());
  set_uniform(splat, "u_to_camera", to_camera);
  set_uniform(splat, "u_eye", c.eye);
  set_uniform(splat, "u_focal", focal);
  set_uniform(splat, "u_viewport", glm::dvec2(c.width, c.height));
  set_uniform(splat, "u_radius", R);
  if (c.perspective) {
    set_uniform(splat, "u_covariance", covariance);
    set_uniform(splat, "u_volume_scale", voxel_volume / (2 * std::numbers::pi));
  } else {
    // One Jacobian, diag(f, f, 1), for every kernel: V = J W S W^T J^T.
    const glm::dmat3 jacobian(glm::dvec3(focal, 0, 0), glm::dvec3(0, focal, 0), glm::dvec3(0, 0, 1));
    const ScreenFootprint f =
        screen_footprint(jacobian * covariance * glm::transpose(jacobian), focal * focal, voxel_volume);
    set_uniform(splat, "u_conic", f.conic);
    set_uniform(splat, "u_weight", f.weight);
    set_uniform(splat, "u_half_size", f.half_size);
  }
  // Entry i of the table at r_i = i R / (n - 1) has coordinate (i + 0.5) / n.
  set_uniform(splat, "u_radial_map", glm::dvec2((kTableRadial - 1.0) / (kTableRadial * R), 0.5 / kTableRadial));
  set_uniform(splat, "u_kernel", 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, kernel_table_.id());
  // Each kernel whole, back to front: C = C_src + (1 - A_src) C_dst.
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glBindVertexArray(quads_.id());
  point_gaussian_instances(instances_, 0);
  glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(sorted_.size()));
  stats.draw_calls = 1;
  stats.triangles = 2 * stats.splats;
}

void SplatRenderer::draw_sheets(const Camera& c, double d, bool early_termination, FrameStats& stats) {
  // Voxel units -> camera axes, and half a block's support (+-1.5 voxels about its centre) along each camera axis.
  const glm::dmat3 to_camera = glm::transpose(glm::dmat3(c.right, c.up, c.forward));
  glm::dmat3 scale(1.0);
  for (int a = 0; a < 3; ++a) scale[a][a] = volume_.spacing[a];
  const glm::dmat3 voxel_to_camera = to_camera * scale;
  const glm::dmat3 half_to_camera = voxel_to_camera * kBlockSupport;
  glm::dvec3 reach(0.0);
  for (int a = 0; a < 3; ++a) reach += glm::abs(half_to_camera[a]);
  const double eye_depth = glm::dot(c.forward, c.eye);

  const glm::vec3 forward_in_voxels(glm::dvec3(voxel_to_camera[0][2], voxel_to_camera[1][2], voxel_to_camera[2][2]));
  const auto depth = [&](const FieldBlock& b) { return double(glm::dot(forward_in_voxels, b.origin + 1.0f)); };
  const DepthBuckets buckets = sort_by_depth(field_, field_sorted_, depth, -INFINITY, d / kBucketsPerSheet);
  stats.splats = field_kernels_;
  if (field_sorted_.empty()) return;
  stream_vertices(instances_, instance_bytes_, field_sorted_.data(),
                  GLsizeiptr(field_sorted_.size() * sizeof(FieldBlock)));
  check_gl("uploading the splats");

  // The lattice planes k d that kernels reach, nearest first; with
  // perspective, only those in front of the eye.
  int64_t k_near = int64_t(std::ceil((double(buckets.lo) * buckets.bucket - reach.z) / d));
  const int64_t k_far = int64_t(std::floor((double(buckets.hi + 1) * buckets.bucket + reach.z) / d));
  if (c.perspective) k_near = std::max(k_near, int64_t(std::floor((eye_depth + 1e-2 * d) / d)) + 1);
  if (k_near > k_far) return;

  const double focal = 0.5 * c.height / c.half_height;
  SheetSplatting splatting;
  splatting.sprite_reach = std::max(reach.x, reach.y);
  splatting.points = &programs_.get({"splat_field.vert.glsl", "splat_field.frag.glsl", {}});
  splatting.quads = &programs_.get({"splat_field.vert.glsl", "splat_field.frag.glsl", {"QUADS"}});
  GLfloat point_sizes[2] = {1, 1};
  glGetFloatv(GL_POINT_SIZE_RANGE, point_sizes);
  GLint viewport_limit[2] = {0, 0};
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport_limit);
  splatting.max_point_size = point_sizes[1];
  splatting.max_viewport = glm::ivec2(viewport_limit[0], viewport_limit[1]);
  // Early splat elimination: tiles of a power of two pixels no smaller than
  // the largest cut (at the nearest sheet), so that a cut spans at most 2 x 2 of them.
  const double largest_scale = c.perspective ? focal / (double(k_near) * d - eye_depth) : focal;
  splatting.tile = 8;
  while (splatting.tile < 2 * largest_scale * splatting.sprite_reach + 2) splatting.tile *= 2;
  if (early_termination && splatting.tile <= kLargestTile) {
    splatting.occlusion = &programs_.get({"fullscreen.vert.glsl", "splat_occlusion.frag.glsl", {}});
    begin_occlusion_map(c, splatting.tile);
  }
  const WindowMap at0 = plane_at_depth(c, 0), at1 = plane_at_depth(c, 1);
  const glm::dvec3 to_voxels = 1.0 / volume_.spacing;
  const glm::vec3 ray_step[3] = {glm::vec3((at1.origin - at0.origin) * to_voxels), glm::vec3((at1.dx - at0.dx) * to_voxels),
                                 glm::vec3((at1.dy - at0.dy) * to_voxels)};
  for (const Program* p : {splatting.points, splatting.quads}) {
    glUseProgram(p->id());
    set_uniform(*p, "u_voxel_to_camera", voxel_to_camera);
    set_uniform(*p, "u_eye_in_camera", to_camera * c.eye);
    set_uniform(*p, "u_reach", reach);
    set_uniform(*p, "u_half_to_camera", half_to_camera);
    set_uniform(*p, "u_dims", glm::dvec3(volume_.dims));
    glUniform3fv(uniform_location(*p, "u_ray_step"), 3, &ray_step[0].x);
    set_uniform(*p, "u_viewport", glm::dvec2(c.width, c.height));
    set_uniform(*p, "u_occlusion", 3);
    set_uniform(*p, "u_tile", splatting.occlusion ? splatting.tile : 0);
    set_uniform(*p, "u_opaque", 1.0 - kTerminationEpsilon);
  }
  glEnable(GL_PROGRAM_POINT_SIZE);

  const Box box = volume_.local_box();
  const Program& composite = programs_.get({"fullscreen.vert.glsl", "splat_sheet.frag.glsl", transfer_.shader_defines()});
  set_composite_uniforms(composite, c, box, d, transfer_);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, sheets_[0].color_texture());
  glActiveTexture(GL_TEXTURE5);
  glBindTexture(GL_TEXTURE_2D, sheets_[1].color_texture());
  transfer_.bind(composite, 2);
  glActiveTexture(GL_TEXTURE3);
  glBindTexture(GL_TEXTURE_2D, occlusion_.id());
  // Sheets only touch the pixels of the box's silhouette, and each sheet
  // only those of its blocks' cuts (sheet_rect): a sheet buffer is cleared,
  // composited and read for the occlusion map only there.
  const glm::ivec4 box_rect = screen_rect(c, box, 0);
  glEnable(GL_SCISSOR_TEST);
  std::vector<glm::vec2> block_xy(field_sorted_.size());
  const glm::dvec3 eye_in_camera = to_camera * c.eye;
  for (size_t i = 0; i < field_sorted_.size(); ++i)
    block_xy[i] = glm::vec2(glm::dvec2(voxel_to_camera * (glm::dvec3(field_sorted_[i].origin) + 1.0) - eye_in_camera));

  // Each sheet is composited as the back of the slab in front of it; the
  // sheets before the first and after the last are empty (cleared by begin_frame).
  glm::ivec4 held[2] = {glm::ivec4(0), glm::ivec4(0)};   // where sheets_[i] may hold non-zero values
  for (int64_t k = k_near; k <= k_far + 1; ++k) {
    const double z = double(k) * d - eye_depth;
    // The kernels whose centres lie within the support's reach of the plane.
    const size_t first = k > k_far ? 0 : buckets.first_at(double(k) * d + reach.z);
    const size_t last = k > k_far ? 0 : buckets.first_at(double(k) * d - reach.z - buckets.bucket);
    const double scale = c.perspective ? focal / z : focal;
    glm::ivec4& back = held[k & 1];
    clear_sheet(k, back);
    back = sheet_rect(c, block_xy, first, last, scale, glm::dvec2(reach), box_rect);
    if (last > first) splat_sheet(splatting, c, k, z, scale, first, last, box_rect, stats);
    const glm::ivec4 slab = rect_union(held[(k - 1) & 1], back);
    if (is_empty(slab)) continue;
    composite_slab(composite, k, z, slab, stats);
    if (splatting.occlusion) update_occlusion_map(*splatting.occlusion, c, splatting.tile, slab);
  }
  glActiveTexture(GL_TEXTURE5);
  glBindTexture(GL_TEXTURE_2D, 0);
  glActiveTexture(GL_TEXTURE3);
  glBindTexture(GL_TEXTURE_2D, 0);
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_1D, 0);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, 0);
}

// The occlusion map for a frame of camera c: one R32F texel per tile of
// `tile` pixels, all 0 (nothing is opaque yet).
void SplatRenderer::begin_occlusion_map(const Camera& c, int tile) {
  const glm::ivec2 size((c.width + tile - 1) / tile, (c.height + tile - 1) / tile);
  if (!occlusion_ || size != occlusion_size_) {
    occlusion_framebuffer_.reset();
    occlusion_ = create_texture();
    glBindTexture(GL_TEXTURE_2D, occlusion_.id());
    set_texture_sampling(GL_TEXTURE_2D, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, size.x, size.y, 0, GL_RED, GL_FLOAT, nullptr);
    glBindTexture(GL_TEXTURE_2D, 0);
    check_gl("allocating the occlusion map");
    occlusion_framebuffer_ = create_framebuffer(occlusion_, "occlusion map");
    occlusion_size_ = size;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, occlusion_framebuffer_.id());
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT);
}

// The least opacity of the image so far over each tile that `rect` (the
// pixels the last slab composited) touches.
void SplatRenderer::update_occlusion_map(const Program& occlusion, const Camera& c, int tile, const glm::ivec4& rect) {
  glBindFramebuffer(GL_FRAMEBUFFER, occlusion_framebuffer_.id());
  glViewport(0, 0, occlusion_size_.x, occlusion_size_.y);
  glScissor(rect.x / tile, rect.y / tile, (rect.x + rect.z + tile - 1) / tile - rect.x / tile,
            (rect.y + rect.w + tile - 1) / tile - rect.y / tile);
  glDisable(GL_BLEND);
  glUseProgram(occlusion.id());
  set_uniform(occlusion, "u_image", 4);
  set_uniform(occlusion, "u_tile", tile);
  glActiveTexture(GL_TEXTURE4);
  glBindTexture(GL_TEXTURE_2D, target_.color_texture());
  draw_fullscreen_triangle(no_vertices_);
  glBindTexture(GL_TEXTURE_2D, 0);
  glEnable(GL_BLEND);
  glViewport(0, 0, c.width, c.height);
}

// Adds kernels [first, last) of this frame's list at the plane of camera
// depth z (`scale` pixels per world unit there) to sheet k's buffer, inside
// `scissor`: as point sprites, with the viewport grown by half a sprite past
// the image, or as quads where a sprite would be too large.
void SplatRenderer::splat_sheet(const SheetSplatting& splatting, const Camera& c, int64_t k, double z, double scale,
                                size_t first, size_t last, const glm::ivec4& scissor, FrameStats& stats) {
  glBindFramebuffer(GL_FRAMEBUFFER, sheets_[k & 1].framebuffer());
  glScissor(scissor.x, scissor.y, scissor.z, scissor.w);
  const double sprite = 2 * scale * splatting.sprite_reach + 1;
  const int guard = int(std::ceil(0.5 * sprite)) + 1;
  const bool points = sprite <= splatting.max_point_size && c.width + 2 * guard <= splatting.max_viewport.x &&
                      c.height + 2 * guard <= splatting.max_viewport.y;
  const Program& splat = points ? *splatting.points : *splatting.quads;
  glUseProgram(splat.id());
  set_uniform(splat, "u_sheet_depth", z);
  set_uniform(splat, "u_scale", scale);
  set_uniform(splat, "u_guard", points ? double(guard) : 0.0);
  const WindowMap plane = plane_at_depth(c, z);
  const glm::dvec3 to_voxels = 1.0 / volume_.spacing;
  set_uniform(splat, "u_plane_origin", plane.origin * to_voxels);
  set_uniform(splat, "u_plane_dx", plane.dx * to_voxels);
  set_uniform(splat, "u_plane_dy", plane.dy * to_voxels);
  glBlendFunc(GL_ONE, GL_ONE);
  if (points) {
    glViewport(-guard, -guard, c.width + 2 * guard, c.height + 2 * guard);
    glBindVertexArray(field_points_.id());
    glDrawArrays(GL_POINTS, GLint(first), GLsizei(last - first));
    glViewport(0, 0, c.width, c.height);
  } else {
    glBindVertexArray(field_quads_.id());
    point_field_blocks(instances_, GLsizeiptr(first));
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(last - first));
    stats.triangles += 2 * int64_t(last - first);
  }
  ++stats.draw_calls;
  ++stats.slices;
}

// Zeroes sheet k's buffer, which holds non-zero values only inside `held`.
void SplatRenderer::clear_sheet(int64_t k, const glm::ivec4& held) {
  if (is_empty(held)) return;
  glBindFramebuffer(GL_FRAMEBUFFER, sheets_[k & 1].framebuffer());
  glScissor(held.x, held.y, held.z, held.w);
  glClear(GL_COLOR_BUFFER_BIT);
}

// Classifies the slab between sheets k - 1 and k (at camera depth z) in
// the pixels `rect` and composites it behind the image so far.
void SplatRenderer::composite_slab(const Program& composite, int64_t k, double z, const glm::ivec4& rect,
                                   FrameStats& stats) {
  glBindFramebuffer(GL_FRAMEBUFFER, target_.framebuffer());
  glScissor(rect.x, rect.y, rect.z, rect.w);
  glUseProgram(composite.id());
  set_uniform(composite, "u_sheet_depth", z);
  set_uniform(composite, "u_front", (k - 1) & 1 ? 5 : 1);
  set_uniform(composite, "u_back", k & 1 ? 5 : 1);
  // Front to back: C += (1 - A_dst) C_src.
  glBlendFunc(GL_ONE_MINUS_DST_ALPHA, GL_ONE);
  draw_fullscreen_triangle(no_vertices_);
  ++stats.draw_calls;
}

Image SplatRenderer::read_image() {
  context_.make_current();
  return target_.read_image();
}

}  // namespace lamina
