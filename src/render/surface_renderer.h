// The isosurface drawn with GL (docs/isosurfaces.md, "Surfaces drawn"): the
// mesh of surface/isosurface.h, opaque and shaded (transfer/surface_style.h),
// into a colour target and a per-pixel view depth where slice3d's rays end
// (RenderParams::ray_end_texture); then the volume's frame is composited over it.
//
//   SurfaceRenderer surface(context);
//   surface.set_volume(volume);
//   surface.set_mesh(extract_isosurface(volume, {.isovalues = {500}}));
//   surface.draw(camera, style, params.shading_params);
//   params.ray_end_texture = surface.ray_end_texture();
//   volume_renderer->draw(camera, params);               // rays end at the surface
//   surface.composite(volume_renderer->color_texture()); // V + (1 - V.a) S
//   Image image = surface.read_image();
#pragma once

#include <cstdint>

#include "lamina/geometry/camera.h"
#include "lamina/gl/context.h"
#include "lamina/gl/resources.h"
#include "lamina/image/image.h"
#include "lamina/render/render_target.h"
#include "lamina/surface/isosurface.h"
#include "lamina/transfer/surface_style.h"

namespace lamina {

// The largest volume whose gradients the surface samples per fragment (RGB16F, 6 bytes a voxel).
inline constexpr int64_t kSurfaceGradientVoxels = int64_t(1) << 24;

// Host memory a surface drawn takes, counted as if at once: the mesh
// extracted, its interleaved copy and, where the GL's buffers and textures
// are host memory (`in_host`), the buffers and the gradient texture; the
// gradients' float copy while they upload.
int64_t surface_host_bytes(const Volume& volume, uint64_t vertices, uint64_t triangles, bool in_host);

class SurfaceRenderer {
 public:
  explicit SurfaceRenderer(Context& context) : context_(context) {}

  // Uploads the central-difference gradients (SPEC 3) of the volume the
  // meshes are extracted from, as a 3D texture whose linear filter gives each
  // fragment the trilinear gradient at its own point, the normal the
  // reference takes; a volume above kSurfaceGradientVoxels, or left in its
  // chunks (Volume::chunks), keeps the mesh's vertex normals instead. Once per volume: every mesh of it reuses them.
  void set_volume(const Volume& volume);
  // Uploads the mesh (positions and normals interleaved, triangles indexed).
  void set_mesh(const surface_mesh& mesh);
  int64_t triangles() const { return index_count_ / 3; }

  // Draws the mesh with `world_camera` into the colour (premultiplied, alpha 1
  // on the surface) and view-depth targets of the camera's size.
  void draw(const Camera& world_camera, const SurfaceStyle& style, const ShadingParams& shading);
  // R32F, row 0 at the bottom: per pixel the depth along Camera::forward from
  // Camera::eye of the nearest surface, +inf where there is none.
  GLuint ray_end_texture() const { return depth_along_.id(); }

  // The frame: `volume_color` (premultiplied RGBA of the camera's size, 0: no
  // volume) over the last draw's surface.
  void composite(GLuint volume_color);
  GLuint color_texture() const { return output_.color_texture(); }
  Image read_image() const { return output_.read_image(); }

 private:
  void resize(int width, int height);

  Context& context_;
  ProgramCache programs_;
  Buffer vertices_;
  Buffer indices_;
  VertexArray layout_;
  VertexArray no_vertices_;
  int64_t index_count_ = 0;
  Texture gradients_;                  // none: the vertex normals
  glm::dmat4 world_to_texture_{1.0};   // world point -> the gradient texture's coordinates
  glm::dmat3 world_direction_{1.0};    // the volume's direction: its frame's gradient to the world's
  double gradient_threshold_ = 0;
  glm::dvec3 bounds_min_{0.0}, bounds_max_{0.0};
  // The surface's own targets: colour, depth along the view, the depth test's buffer.
  Texture color_;
  Texture depth_along_;
  Texture depth_buffer_;
  Framebuffer framebuffer_;
  int width_ = 0, height_ = 0;
  RenderTarget output_;
};

}  // namespace lamina
