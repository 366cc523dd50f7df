// Where each panel of the viewer window sits, and how a slice panel maps
// its pixels to the volume.
//
// The window, in framebuffer pixels with y down from the top edge:
//
//   +------------------------+---------+--------------+
//   |                        | axial   |              |
//   |  3D view               +---------+   controls   |
//   |  (the left W x H)      | coronal |   (ImGui)    |
//   |                        +---------+              |
//   |                        | sagittal|              |
//   +------------------------+---------+--------------+
//
// The slice column is S = H / 3 pixels wide and each slice panel S x S, so a
// window of (W + H / 3 + kControlsWidth) x H has a W x H 3D view at (0, 0).
#pragma once

#include <array>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <optional>

namespace lamina {

inline constexpr int kControlsWidth = 380;

struct Rect {
  int x = 0, y = 0;    // top-left corner, y down
  int width = 0, height = 0;
  bool contains(glm::dvec2 p) const { return p.x >= x && p.y >= y && p.x < x + width && p.y < y + height; }
};

// The slice panels, named for the volume axis they hold fixed (axis 2, 1, 0).
enum class SliceAxis { axial = 2, coronal = 1, sagittal = 0 };
inline constexpr std::array<SliceAxis, 3> kSliceAxes = {SliceAxis::axial, SliceAxis::coronal, SliceAxis::sagittal};

struct Layout {
  Rect view;                     // the 3D view
  std::array<Rect, 3> slices;    // axial, coronal, sagittal, top to bottom
  Rect controls;
};

// The layout of a width x height framebuffer.
Layout make_layout(int width, int height);
// The window size that gives a view_width x view_height 3D view.
glm::ivec2 window_size_for_view(int view_width, int view_height);

// A slice panel shows volume axes (u, v) with the fixed axis `axis`:
// axial (x right, y up), coronal (x right, z up), sagittal (y right, z up),
// letterboxed so a world unit has the same length across and up.
struct SliceGeometry {
  int fixed = 2, u = 0, v = 1;   // volume axes
  Rect image;                    // where the slice's picture lies inside the panel
};
SliceGeometry slice_geometry(SliceAxis axis, const Rect& panel, const glm::dvec3& extent);

// The texture coordinates (along u and v, in [0, 1]) under framebuffer point
// `p`, or none outside the picture.
std::optional<glm::dvec2> slice_coordinates(const SliceGeometry& geometry, glm::dvec2 p);

}  // namespace lamina
