// The viewer's own GL drawing into the window: the renderer's frame in the
// 3D panel, the three slice panels and the slice planes' outlines over the
// 3D view. Everything draws into the default framebuffer; rectangles are
// given in framebuffer pixels with y down (layout.h) and turned into GL's
// y-up viewports here.
#pragma once

#include <array>
#include <glm/vec3.hpp>
#include <optional>

#include "lamina/gl/resources.h"
#include "layout.h"
#include "lamina/render/volume_texture.h"
#include "lamina/volume/volume.h"

namespace lamina {

// Colours of the axes a plane holds fixed: x (sagittal) red, y (coronal)
// green, z (axial) blue; used for the panel frames, crosshair lines and
// the outlines in the 3D view alike.
inline constexpr std::array<glm::vec3, 3> kAxisColors = {glm::vec3(0.95f, 0.25f, 0.25f),
                                                         glm::vec3(0.25f, 0.9f, 0.3f),
                                                         glm::vec3(0.3f, 0.55f, 1.0f)};

struct WindowLevel {
  double window = 1;   // width of the data values spread from black to white
  double level = 0.5;  // data value shown mid-grey
};

class PanelPainter {
 public:
  PanelPainter();

  // Uploads the volume for the slice panels (the renderer keeps its own copy).
  void set_volume(const Volume& volume, const Capabilities& caps);

  // The renderer's colour texture (premultiplied, the panel's size) over `background`.
  void draw_image(unsigned texture, const Rect& panel, const glm::vec3& background, int framebuffer_height);

  // The slice through `crosshair` (texture coordinates in [0, 1]^3) that
  // holds geometry.fixed constant, in grey levels.
  void draw_slice(const SliceGeometry& geometry, const Rect& panel, const glm::dvec3& crosshair,
                  const WindowLevel& window_level, int framebuffer_height);

  // The outlines of the three slice planes through `crosshair`, seen with
  // `world_camera` (whose size is the panel's), drawn over the panel.
  void draw_plane_outlines(const Volume& volume, const Camera& world_camera, const glm::dvec3& crosshair,
                           const Rect& panel, int framebuffer_height);

 private:
  Program image_program_;
  Program slice_program_;
  Program line_program_;
  VertexArray no_vertices_;   // full-panel passes draw from gl_VertexID
  VertexArray line_vertices_;
  Buffer line_buffer_;
  std::optional<VolumeTexture> volume_;
};

}  // namespace lamina
