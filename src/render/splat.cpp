#include "render/splat.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

#include "common/error.h"
#include "geometry/slicing.h"
#include "render/transfer_texture.h"
#include "render/uniforms.h"

namespace lamina {

namespace {

// The integrated-kernel table's resolution: the sheets' parts telescope to
// the whole footprint whatever it is, so it only sets how smooth a slab is.
constexpr int kTableRadial = 128;
constexpr int kTableDepth = 256;
// Kernels are sorted into buckets of this fraction of the sheet thickness
// (and, without sheets, by their exact depth within a bucket).
constexpr int kBucketsPerSheet = 4;

// The instanced attributes of the bound vertex array read `instances` from its `first` kernel on.
void point_instances(const Buffer& instances, GLsizeiptr first) {
  glBindBuffer(GL_ARRAY_BUFFER, instances.id());
  const GLsizei stride = sizeof(Splat);
  const auto at = [&](size_t member) { return reinterpret_cast<const void*>(first * stride + GLsizeiptr(member)); };
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, at(offsetof(Splat, position)));
  glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, stride, at(offsetof(Splat, extinction)));
  glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride, at(offsetof(Splat, color)));
}

// The pixel rectangle (x, y, width, height) that `box`, grown by `margin`,
// covers on screen; the whole viewport where a corner is not in front of a
// perspective eye.
glm::ivec4 screen_rect(const Camera& c, const Box& box, double margin) {
  const glm::ivec4 all(0, 0, c.width, c.height);
  const double focal = 0.5 * c.height / c.half_height;
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 corner((i & 1) ? box.max.x + margin : box.min.x - margin,
                            (i & 2) ? box.max.y + margin : box.min.y - margin,
                            (i & 4) ? box.max.z + margin : box.min.z - margin);
    const glm::dvec3 v = corner - c.eye;
    const double z = glm::dot(c.forward, v);
    if (c.perspective && z <= 1e-9) return all;
    const double scale = c.perspective ? focal / z : focal;
    const glm::dvec2 p = glm::dvec2(0.5 * c.width, 0.5 * c.height) +
                         scale * glm::dvec2(glm::dot(c.right, v), glm::dot(c.up, v));
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const int x0 = std::clamp(int(std::floor(lo.x)) - 1, 0, c.width), y0 = std::clamp(int(std::floor(lo.y)) - 1, 0, c.height);
  const int x1 = std::clamp(int(std::ceil(hi.x)) + 1, 0, c.width), y1 = std::clamp(int(std::ceil(hi.y)) + 1, 0, c.height);
  return {x0, y0, x1 - x0, y1 - y0};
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
  no_vertices_ = create_vertex_array();
  glBindVertexArray(quads_.id());
  for (GLuint a = 0; a < 3; ++a) {
    glEnableVertexAttribArray(a);
    glVertexAttribDivisor(a, 1);
  }
  point_instances(instances_, 0);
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
  if (tf_) {
    table_ = make_transfer_table(*tf_, volume);
    splats_ = classify_splats(volume_, values_, table_);
  }
}

void SplatRenderer::set_transfer_function(const TransferFunction& tf) {
  if (values_.empty()) throw_gl("splat", "set_transfer_function() before set_volume()");
  // Its footprints blend neighbouring voxels' colours; labels must not be.
  if (tf.categorical) throw_usage("--mode", "splat cannot classify labels (categorical transfer function): use slice3d or reference");
  if (tf_ && same_transfer_function(*tf_, tf)) return;
  table_ = make_transfer_table(tf, volume_);
  splats_ = classify_splats(volume_, values_, table_);
  tf_ = tf;
}

FrameStats SplatRenderer::draw(const Camera& world_camera, const RenderParams& params) {
  if (values_.empty() || !tf_) throw_gl("splat", "draw() before set_volume() and set_transfer_function()");
  if (params.mip) throw_usage("--mip", "is not available in splat mode");
  if (params.shading) throw_usage("--shading", "is not available in splat mode");
  if (params.preintegrated) throw_usage("--preintegrated", "is not available in splat mode");
  context_.make_current();

  const Camera c = camera_in_volume_frame(world_camera, volume_);
  const Box box = volume_.local_box();
  const double d = resolve_sample_distance(box, volume_.spacing, c.forward,
                                           SamplingRequest{params.slices, params.sample_distance});
  // The kernel's covariance in camera axes (right, up, forward): W S W^T.
  const glm::dmat3 to_camera = glm::transpose(glm::dmat3(c.right, c.up, c.forward));
  glm::dmat3 spread(0.0);
  for (int a = 0; a < 3; ++a) spread[a][a] = std::pow(kSplatSigma * volume_.spacing[a], 2);
  const glm::dmat3 covariance = to_camera * spread * glm::transpose(to_camera);
  // How far a kernel reaches in depth: the ellipsoid's extent along the view.
  const double reach = kSplatRadius * std::sqrt(covariance[2][2]);
  const double eye_depth = glm::dot(c.forward, c.eye);
  const double nearest = c.perspective ? eye_depth + reach + 1e-2 * d : -INFINITY;

  // Counting sort of the kernels by depth z = dot(forward, p) into buckets
  // of the plane lattice (planes at k d), farthest first.
  const double bucket = d / kBucketsPerSheet;
  std::vector<int64_t> key(splats_.size());
  int64_t lo = INT64_MAX, hi = INT64_MIN;
  for (size_t i = 0; i < splats_.size(); ++i) {
    const double z = glm::dot(c.forward, glm::dvec3(splats_[i].position));
    if (z <= nearest) {
      key[i] = INT64_MIN;
      continue;
    }
    key[i] = int64_t(std::floor(z / bucket));
    lo = std::min(lo, key[i]);
    hi = std::max(hi, key[i]);
  }
  sorted_.clear();
  // start[q]: the first kernel of bucket hi - q in sorted_.
  std::vector<size_t> start;
  if (lo <= hi) {
    start.assign(size_t(hi - lo + 2), 0);
    for (int64_t k : key)
      if (k != INT64_MIN) ++start[size_t(hi - k) + 1];
    for (size_t q = 1; q < start.size(); ++q) start[q] += start[q - 1];
    sorted_.resize(start.back());
    std::vector<size_t> next(start.begin(), start.end() - 1);
    for (size_t i = 0; i < splats_.size(); ++i)
      if (key[i] != INT64_MIN) sorted_[next[size_t(hi - key[i])]++] = splats_[i];
    // Composited whole, kernels need their exact order: farthest centre first.
    if (!params_.sheet_buffers) {
      const glm::vec3 forward(c.forward);
      for (size_t q = 0; q + 1 < start.size(); ++q)
        std::sort(sorted_.begin() + ptrdiff_t(start[q]), sorted_.begin() + ptrdiff_t(start[q + 1]),
                  [&](const Splat& a, const Splat& b) {
                    return glm::dot(forward, a.position) > glm::dot(forward, b.position);
                  });
    }
  }
  FrameStats stats;
  stats.sample_distance = d;
  stats.splats = int64_t(sorted_.size());

  stream_vertices(instances_, instance_bytes_, sorted_.data(), GLsizeiptr(sorted_.size() * sizeof(Splat)));
  check_gl("uploading the splats");

  const Capabilities& caps = context_.capabilities();
  const bool sheets = params_.sheet_buffers;
  // Both targets first: allocating one unbinds the active texture unit.
  if (sheets) sheet_.begin_frame(caps, c.width, c.height, FramebufferFormat::rgba32f);
  target_.begin_frame(caps, c.width, c.height, params.framebuffer);
  if (sorted_.empty()) {
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return stats;
  }

  std::vector<std::string> defines;
  if (sheets) defines.push_back("SHEETS");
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
    set_uniform(splat, "u_depth_slope", f.depth_slope);
    set_uniform(splat, "u_depth_sigma", f.depth_sigma);
    set_uniform(splat, "u_weight", f.weight);
    set_uniform(splat, "u_half_size", f.half_size);
  }
  // Entry i of the table at r_i = i R / (n - 1) has coordinate (i + 0.5) / n; likewise zeta_j = -R + 2 R j / (m - 1).
  set_uniform(splat, "u_radial_map",
              glm::dvec2((kTableRadial - 1.0) / (kTableRadial * R), 0.5 / kTableRadial));
  set_uniform(splat, "u_depth_map",
              glm::dvec2((kTableDepth - 1.0) / (kTableDepth * 2 * R), 0.5 / kTableDepth + 0.5 * (kTableDepth - 1.0) / kTableDepth));
  set_uniform(splat, "u_kernel", 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, kernel_table_.id());
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
  glBindVertexArray(quads_.id());

  if (!sheets) {
    // Each kernel whole, back to front: C = C_src + (1 - A_src) C_dst.
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    point_instances(instances_, 0);
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(sorted_.size()));
    stats.draw_calls = 1;
    stats.triangles = 2 * stats.splats;
  } else {
    const Program& composite = programs_.get({"fullscreen.vert.glsl", "splat_sheet.frag.glsl", {}});
    glUseProgram(composite.id());
    set_uniform(composite, "u_sheet", 1);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, sheet_.color_texture());
    // Sheets only touch the pixels the box's kernels can reach.
    const glm::ivec4 rect = screen_rect(c, box, R * kSplatSigma * std::max({volume_.spacing.x, volume_.spacing.y,
                                                                              volume_.spacing.z}));
    glEnable(GL_SCISSOR_TEST);
    glScissor(rect.x, rect.y, rect.z, rect.w);
    // The first kernel of the buckets holding depths up to z (farthest first).
    const auto first_at = [&](double z) {
      const int64_t b = std::clamp(int64_t(std::floor(z / bucket)), lo - 1, hi);
      return start[size_t(hi - b)];
    };
    const double z_far = double(hi + 1) * bucket + reach;
    const double z_near = double(lo) * bucket - reach;
    for (int64_t k = int64_t(std::floor(z_far / d)); k >= int64_t(std::floor(z_near / d)); --k) {
      // Slab [k d, (k + 1) d]: the kernels whose centres lie within `reach` of it.
      const size_t first = first_at((k + 1) * d + reach);
      const size_t last = first_at(k * d - reach - bucket);
      if (last <= first) continue;
      glBindFramebuffer(GL_FRAMEBUFFER, sheet_.framebuffer());
      glClear(GL_COLOR_BUFFER_BIT);
      glUseProgram(splat.id());
      set_uniform(splat, "u_slab", glm::dvec2(k * d - eye_depth, (k + 1) * d - eye_depth));
      // Extinction and extinction-weighted colour add up within a sheet.
      glBlendFunc(GL_ONE, GL_ONE);
      glBindVertexArray(quads_.id());
      point_instances(instances_, GLsizeiptr(first));
      glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(last - first));
      stats.triangles += 2 * int64_t(last - first);
      glBindFramebuffer(GL_FRAMEBUFFER, target_.framebuffer());
      glUseProgram(composite.id());
      glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
      glBindVertexArray(no_vertices_.id());
      glDrawArrays(GL_TRIANGLES, 0, 3);
      stats.draw_calls += 2;
      ++stats.slices;
    }
    glDisable(GL_SCISSOR_TEST);
    glBindTexture(GL_TEXTURE_2D, 0);
    glActiveTexture(GL_TEXTURE0);
  }
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glDisable(GL_BLEND);
  glUseProgram(0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("drawing splat");
  return stats;
}

Image SplatRenderer::read_image() {
  context_.make_current();
  return target_.read_image();
}

}  // namespace lamina
