#include "lamina/render/slice2d.h"

#include <algorithm>
#include <cmath>

#include "lamina/common/error.h"
#include "lamina/render/mip_resolve.h"
#include "lamina/render/slice_frame.h"
#include "lamina/render/uniforms.h"
#include "lamina/volume/gradient.h"

namespace lamina {

int stack_axis(const glm::dvec3& forward) {
  const glm::dvec3 a = glm::abs(forward);
  if (a.x >= a.y && a.x >= a.z) return 0;
  return a.y >= a.z ? 1 : 2;
}

Slice2dRenderer::Slice2dRenderer(Context& context) : context_(context) {
  context_.make_current();
  vertex_buffer_ = create_buffer();
  slice_vertices_ = create_vec4_vertex_array(vertex_buffer_);
  no_vertices_ = create_vertex_array();
  check_gl("setting up slice2d");
}

// The members' GL objects are deleted after this body, with the context current.
Slice2dRenderer::~Slice2dRenderer() {
  context_.make_current_for_teardown();
}

void Slice2dRenderer::set_volume(const Volume& volume) {
  if (volume.voxels.size() != size_t(volume.voxel_count()) * voxel_size(volume.type))
    throw_bad_input(volume.source, "voxel buffer does not match its dimensions");
  context_.make_current();
  volume_ = volume;
  stacks_ = {};
  gradient_stacks_ = {};
  std::optional<TransferFunction> tf;
  if (transfer_.ready()) tf = transfer_.transfer_function();
  transfer_.invalidate();
  if (tf) transfer_.update(*tf, volume_, context_.capabilities());
}

void Slice2dRenderer::set_transfer_function(const TransferFunction& tf) {
  if (volume_.voxels.empty()) throw_gl("slice2d", "set_transfer_function() before set_volume()");
  // Its layers are blended in the shader; labels must not be.
  if (tf.categorical) throw_usage("mode", "slice2d cannot classify labels (categorical transfer function): use slice3d or reference");
  context_.make_current();
  transfer_.update(tf, volume_, context_.capabilities());
}

int64_t Slice2dRenderer::stack_bytes() const {
  int64_t bytes = 0;
  for (const auto* stacks : {&stacks_, &gradient_stacks_})
    for (const std::optional<TextureStack>& s : *stacks)
      if (s) bytes += s->bytes;
  return bytes;
}

const TextureStack& Slice2dRenderer::volume_stack(int axis) {
  std::optional<TextureStack>& s = stacks_[size_t(axis)];
  if (!s) s = upload_volume_stack(volume_, axis, context_.capabilities());
  return *s;
}

const TextureStack& Slice2dRenderer::gradient_stack(int axis) {
  std::optional<TextureStack>& s = gradient_stacks_[size_t(axis)];
  if (!s) {
    // Gradients cost 12 bytes a voxel on the host: made for the upload and dropped.
    s = upload_gradient_stack(volume_, central_difference_gradients(volume_), axis, context_.capabilities());
    gradient_threshold_ = gradient_threshold(volume_);
  }
  return *s;
}

FrameStats Slice2dRenderer::draw(const Camera& world_camera, const RenderParams& params) {
  if (volume_.voxels.empty() || !transfer_.ready())
    throw_gl("slice2d", "draw() before set_volume() and set_transfer_function()");
  check_render_params(RenderMode::slice2d, params);
  context_.make_current();

  const Camera camera = camera_in_volume_frame(world_camera, volume_);
  const int axis = stack_axis(camera.forward);
  glm::dvec3 normal(0.0);
  normal[axis] = camera.forward[axis] < 0 ? -1.0 : 1.0;
  const double d = resolve_sample_distance(volume_.local_box(), volume_.spacing, normal,
                                           SamplingRequest{params.slices, params.sample_distance});
  const SliceFrame frame = plan_slice_frame(volume_, world_camera, normal, d);
  const TextureStack& stack = volume_stack(axis);
  const TextureStack* gradients = params.shading ? &gradient_stack(axis) : nullptr;

  // The planes back to front, in runs that read the same chunk of the stack.
  // Plane k sits at p[axis] = normal[axis] * k d, layer coordinate p[axis] / spacing - 1/2.
  const double spacing = volume_.spacing[axis];
  auto chunk_of_plane = [&](int64_t k) {
    return stack.chunk_of(int(std::floor(normal[axis] * frame.lattice.offset(k) / spacing - 0.5)));
  };
  struct Run {
    int chunk = 0;
    GLint first = 0;
    GLsizei count = 0;
  };
  std::vector<Run> runs;
  SliceMesh mesh;
  for (int64_t k = frame.lattice.last; k >= frame.lattice.first;) {
    const int chunk = chunk_of_plane(k);
    int64_t lo = k;
    while (lo - 1 >= frame.lattice.first && chunk_of_plane(lo - 1) == chunk) --lo;
    const size_t start = mesh.vertices.size();
    append_slice_mesh(frame.box, frame.lattice, lo, k, mesh);
    if (mesh.vertices.size() > start) runs.push_back({chunk, GLint(start), GLsizei(mesh.vertices.size() - start)});
    k = lo - 1;
  }
  FrameStats stats;
  stats.sample_distance = d;
  stats.slices = mesh.slices;
  stats.polygon_vertices = mesh.polygon_vertices;
  stats.triangles = mesh.triangles();
  stats.draw_calls = int64_t(runs.size());

  stream_vertices(vertex_buffer_, vertex_buffer_bytes_, mesh.vertices.data(),
                  GLsizeiptr(mesh.vertices.size() * sizeof(glm::vec4)));
  check_gl("uploading the slice2d polygons");

  const Capabilities& caps = context_.capabilities();
  RenderTarget& target = params.mip ? maximum_ : target_;
  target.begin_frame(caps, world_camera.width, world_camera.height,
                     params.mip ? FramebufferFormat::rgba32f : params.framebuffer);
  if (!runs.empty()) {
    std::vector<std::string> variant = transfer_.shader_defines();
    if (params.mip) variant.push_back("MIP");
    else if (params.shading) variant.push_back("SHADING");
    const bool ray_end = params.ray_end_texture != 0 && !params.mip;
    if (ray_end) variant.push_back("RAY_END");
    const Program& p = programs_.get({"slice2d.vert.glsl", "slice2d.frag.glsl", variant});
    glUseProgram(p.id());
    // (u, v) = p[layer axes] / extent, layer coordinate = p[axis] / spacing - 1/2.
    const glm::ivec2 uv = layer_axes(axis);
    const glm::dvec3 extent = frame.box.extent();
    glm::dmat3 to_stack(0.0);
    to_stack[uv.x][0] = 1.0 / extent[uv.x];
    to_stack[uv.y][1] = 1.0 / extent[uv.y];
    to_stack[axis][2] = 1.0 / spacing;
    set_uniform(p, "u_view_projection", frame.view_projection);
    set_uniform(p, "u_to_stack", to_stack);
    set_uniform(p, "u_stack_offset", glm::dvec3(0.0, 0.0, -0.5));
    set_uniform(p, "u_layers", double(stack.layers));
    set_uniform(p, "u_extent", extent);
    set_uniform(p, "u_eye", frame.camera.eye);
    set_uniform(p, "u_view", frame.camera.forward);
    set_uniform(p, "u_normal", normal);
    set_uniform(p, "u_perspective", frame.camera.perspective ? 1 : 0);
    set_uniform(p, "u_sample_distance", d);
    set_uniform(p, "u_first_plane", double(frame.lattice.first));
    set_uniform(p, "u_last_plane", double(frame.lattice.last));
    set_uniform(p, "u_value_map", glm::dvec2(stack.value_scale, stack.value_offset));
    set_uniform(p, "u_table_map", transfer_.coordinate_map());
    set_uniform(p, "u_stack", 0);
    transfer_.bind(p, 1);
    if (gradients) {
      const ShadingParams& s = params.shading_params;
      set_uniform(p, "u_gradient_stack", 2);
      set_uniform(p, "u_gradient_threshold", gradient_threshold_);
      set_uniform(p, "u_shading", glm::dvec4(s.ambient, s.diffuse, s.specular, s.shininess));
    }
    if (ray_end) {
      glActiveTexture(GL_TEXTURE3);
      glBindTexture(GL_TEXTURE_2D, params.ray_end_texture);
      set_uniform(p, "u_ray_end", 3);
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
    for (const Run& run : runs) {
      const StackChunk& chunk = stack.chunks[size_t(run.chunk)];
      set_uniform(p, "u_layer_base", double(chunk.layers.first));
      set_uniform(p, "u_chunk_layers", double(chunk.layers.count));
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D_ARRAY, chunk.texture.id());
      if (gradients) {
        glActiveTexture(GL_TEXTURE2);
        glBindTexture(GL_TEXTURE_2D_ARRAY, gradients->chunks[size_t(run.chunk)].texture.id());
      }
      glDrawArrays(GL_TRIANGLES, run.first, run.count);
    }
    glBindVertexArray(0);
    glDisable(GL_BLEND);
    glBlendEquation(GL_FUNC_ADD);
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, 0);
    for (GLenum unit : {GL_TEXTURE2, GL_TEXTURE1, GL_TEXTURE0}) {
      glActiveTexture(unit);
      glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
      glBindTexture(GL_TEXTURE_1D, 0);
    }
    glUseProgram(0);
  }
  if (params.mip) {
    target_.begin_frame(caps, world_camera.width, world_camera.height, params.framebuffer);
    draw_mip_resolve(programs_.get({"fullscreen.vert.glsl", "mip_resolve.frag.glsl", transfer_.shader_defines()}), maximum_.color_texture(),
                     transfer_, no_vertices_);
    ++stats.draw_calls;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("drawing slice2d");
  return stats;
}

Image Slice2dRenderer::read_image() {
  context_.make_current();
  return target_.read_image();
}

}  // namespace lamina
