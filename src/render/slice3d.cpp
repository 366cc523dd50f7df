#include "render/slice3d.h"

#include <algorithm>
#include <glm/gtc/type_ptr.hpp>

#include "common/error.h"
#include "volume/gradient.h"

namespace lamina {

namespace {

GLint location(const Program& program, const char* name) { return glGetUniformLocation(program.id(), name); }

void set_uniform(const Program& p, const char* name, float v) { glUniform1f(location(p, name), v); }
void set_uniform(const Program& p, const char* name, int v) { glUniform1i(location(p, name), v); }
void set_uniform(const Program& p, const char* name, const glm::dvec2& v) {
  glUniform2f(location(p, name), float(v.x), float(v.y));
}
void set_uniform(const Program& p, const char* name, const glm::dvec3& v) {
  glUniform3f(location(p, name), float(v.x), float(v.y), float(v.z));
}
void set_uniform(const Program& p, const char* name, const glm::dvec4& v) {
  glUniform4f(location(p, name), float(v.x), float(v.y), float(v.z), float(v.w));
}
void set_uniform(const Program& p, const char* name, const glm::dmat4& m) {
  const glm::mat4 f(m);
  glUniformMatrix4fv(location(p, name), 1, GL_FALSE, glm::value_ptr(f));
}

// The uploaded volume read back as a Volume with the same data values (the
// texel formats are exact for every type but 32-bit integers above 2^24), so
// gradients can be built on demand without keeping the voxels on the host.
Volume download_volume(const Volume& geometry, const VolumeTexture& vt) {
  Volume v = geometry;
  GLenum type = GL_UNSIGNED_BYTE;
  double texel_max = 255.0;
  if (vt.internal_format == GL_R8) {
    v.type = VoxelType::u8;
  } else if (vt.internal_format == GL_R16) {
    v.type = VoxelType::u16;
    type = GL_UNSIGNED_SHORT;
    texel_max = 65535.0;
  } else {
    v.type = VoxelType::f32;
    type = GL_FLOAT;
    texel_max = 1.0;
  }
  // data = texel * scale + offset, texel = stored / texel_max.
  v.rescale_slope = vt.value_scale / texel_max;
  v.rescale_intercept = vt.value_offset;
  v.voxels.resize(size_t(v.voxel_count()) * voxel_size(v.type));
  glBindTexture(GL_TEXTURE_3D, vt.texture.id());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTexImage(GL_TEXTURE_3D, 0, GL_RED, type, v.voxels.data());
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glBindTexture(GL_TEXTURE_3D, 0);
  check_gl("reading " + geometry.source + " back for its gradients");
  update_stored_range(v);
  return v;
}

}  // namespace

Slice3dRenderer::Slice3dRenderer(Context& context) : context_(context) {
  context_.make_current();
  vertex_buffer_ = create_buffer();
  slice_vertices_ = create_vertex_array();
  no_vertices_ = create_vertex_array();
  glBindVertexArray(slice_vertices_.id());
  glBindBuffer(GL_ARRAY_BUFFER, vertex_buffer_.id());
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, sizeof(glm::vec4), nullptr);
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  check_gl("setting up slice3d");
}

// The members' GL objects are deleted after this body, with the context current.
Slice3dRenderer::~Slice3dRenderer() {
  try {
    context_.make_current();
  } catch (const Error&) {
    // A context that cannot be made current has lost its objects already.
  }
}

void Slice3dRenderer::set_volume(const Volume& volume) {
  context_.make_current();
  VolumeTexture vt = upload_volume_texture(volume, context_.capabilities());
  volume_ = volume;
  volume_.voxels = {};
  volume_texture_ = std::move(vt);
  gradient_.reset();
  std::optional<TransferFunction> tf;
  if (transfer_.ready()) tf = transfer_.transfer_function();
  transfer_.invalidate();
  if (tf) transfer_.update(*tf, volume_, context_.capabilities());
}

void Slice3dRenderer::set_transfer_function(const TransferFunction& tf) {
  if (!volume_texture_) throw_gl("slice3d", "set_transfer_function() before set_volume()");
  context_.make_current();
  transfer_.update(tf, volume_, context_.capabilities());
}

const Program& Slice3dRenderer::program(const std::string& vertex, const std::string& fragment,
                                        const std::string& define) {
  const std::string key = vertex + "|" + fragment + "|" + define;
  auto it = programs_.find(key);
  if (it == programs_.end()) {
    ProgramSource source{vertex, fragment, {}};
    if (!define.empty()) source.defines.push_back(define);
    it = programs_.emplace(key, build_program(source)).first;
  }
  return it->second;
}

const Texture& Slice3dRenderer::gradient_texture() {
  if (!gradient_) {
    const Volume full = download_volume(volume_, *volume_texture_);
    gradient_ = upload_gradient_texture(full, context_.capabilities());
    gradient_threshold_ = gradient_threshold(full);
  }
  return gradient_;
}

FrameStats Slice3dRenderer::draw(const Camera& world_camera, const RenderParams& params) {
  if (!volume_texture_ || !transfer_.ready())
    throw_gl("slice3d", "draw() before set_volume() and set_transfer_function()");
  if (params.preintegrated) throw_usage("--preintegrated", "is not available in slice3d yet");
  if (params.shading && params.mip) throw_usage("--shading", "cannot be combined with --mip");
  context_.make_current();

  const Camera camera = camera_in_volume_frame(world_camera, volume_);
  const double d = resolve_sample_distance(volume_.local_box(), volume_.spacing, camera.forward,
                                           SamplingRequest{params.slices, params.sample_distance});
  const SliceFrame frame = plan_slice_frame(volume_, world_camera, camera.forward, d);

  SliceMesh mesh;
  append_slice_mesh(frame.box, frame.lattice, frame.lattice.first, frame.lattice.last, mesh);
  FrameStats stats;
  stats.sample_distance = d;
  stats.slices = mesh.slices;
  stats.polygon_vertices = mesh.polygon_vertices;
  stats.triangles = mesh.triangles();

  // Orphan and refill the buffer each frame; grow it geometrically.
  const GLsizeiptr bytes = GLsizeiptr(mesh.vertices.size() * sizeof(glm::vec4));
  glBindBuffer(GL_ARRAY_BUFFER, vertex_buffer_.id());
  if (bytes > vertex_buffer_bytes_) vertex_buffer_bytes_ = std::max(bytes, 2 * vertex_buffer_bytes_);
  glBufferData(GL_ARRAY_BUFFER, vertex_buffer_bytes_, nullptr, GL_STREAM_DRAW);
  if (bytes > 0) glBufferSubData(GL_ARRAY_BUFFER, 0, bytes, mesh.vertices.data());
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  check_gl("uploading the slice polygons");

  const Capabilities& caps = context_.capabilities();
  if (params.mip) {
    maximum_.begin_frame(caps, world_camera.width, world_camera.height, FramebufferFormat::rgba32f);
    draw_slices(frame, d, params, GLsizei(mesh.vertices.size()));
    target_.begin_frame(caps, world_camera.width, world_camera.height, params.framebuffer);
    resolve_mip();
    stats.draw_calls = mesh.vertices.empty() ? 1 : 2;
  } else {
    target_.begin_frame(caps, world_camera.width, world_camera.height, params.framebuffer);
    draw_slices(frame, d, params, GLsizei(mesh.vertices.size()));
    stats.draw_calls = mesh.vertices.empty() ? 0 : 1;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("drawing slice3d");
  return stats;
}

void Slice3dRenderer::draw_slices(const SliceFrame& frame, double sample_distance, const RenderParams& params,
                                  GLsizei vertices) {
  if (vertices == 0) return;
  const std::string variant = params.mip ? "MIP" : params.shading ? "SHADING" : "";
  const Program& p = program("slice3d.vert.glsl", "slice3d.frag.glsl", variant);
  glUseProgram(p.id());
  const Camera& c = frame.camera;
  set_uniform(p, "u_view_projection", frame.view_projection);
  set_uniform(p, "u_extent", frame.box.extent());
  set_uniform(p, "u_eye", c.eye);
  set_uniform(p, "u_normal", frame.lattice.normal);
  set_uniform(p, "u_perspective", c.perspective ? 1 : 0);
  set_uniform(p, "u_spacing", float(sample_distance));
  set_uniform(p, "u_first_plane", float(frame.lattice.first));
  set_uniform(p, "u_last_plane", float(frame.lattice.last));
  set_uniform(p, "u_value_map", glm::dvec2(volume_texture_->value_scale, volume_texture_->value_offset));
  set_uniform(p, "u_table_map", transfer_.coordinate_map());
  set_uniform(p, "u_volume", 0);
  set_uniform(p, "u_transfer", 1);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_3D, volume_texture_->texture.id());
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_1D, transfer_.texture());
  if (params.shading) {
    const ShadingParams& s = params.shading_params;
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_3D, gradient_texture().id());
    set_uniform(p, "u_gradient", 2);
    set_uniform(p, "u_gradient_threshold", float(gradient_threshold_));
    set_uniform(p, "u_shading", glm::dvec4(s.ambient, s.diffuse, s.specular, s.shininess));
  }

  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  if (params.mip) {
    glBlendEquation(GL_MAX);
  } else {
    // Premultiplied back to front: C = C_src + (1 - A_src) C_dst, likewise A.
    glBlendEquation(GL_FUNC_ADD);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  }
  glBindVertexArray(slice_vertices_.id());
  glDrawArrays(GL_TRIANGLES, 0, vertices);
  glBindVertexArray(0);
  glDisable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
  for (GLenum unit : {GL_TEXTURE2, GL_TEXTURE1, GL_TEXTURE0}) {
    glActiveTexture(unit);
    glBindTexture(GL_TEXTURE_3D, 0);
    glBindTexture(GL_TEXTURE_1D, 0);
  }
  glUseProgram(0);
}

void Slice3dRenderer::resolve_mip() {
  const Program& p = program("fullscreen.vert.glsl", "mip_resolve.frag.glsl", "");
  glUseProgram(p.id());
  set_uniform(p, "u_maximum", 0);
  set_uniform(p, "u_transfer", 1);
  set_uniform(p, "u_unit_distance", float(transfer_.table().unit_distance));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, maximum_.color_texture());
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_1D, transfer_.texture());
  glDisable(GL_BLEND);
  glBindVertexArray(no_vertices_.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glBindTexture(GL_TEXTURE_1D, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glUseProgram(0);
}

Image Slice3dRenderer::read_image() {
  context_.make_current();
  return target_.read_image();
}

}  // namespace lamina
