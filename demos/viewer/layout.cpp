#include "layout.h"

#include <algorithm>
#include <cmath>

namespace lamina {

Layout make_layout(int width, int height) {
  Layout layout;
  const int side = height / 3;
  const int controls = std::min(kControlsWidth, width);
  const int view_width = std::max(0, width - controls - side);
  layout.view = {0, 0, view_width, height};
  for (int k = 0; k < 3; ++k) layout.slices[size_t(k)] = {view_width, k * side, side, side};
  layout.controls = {width - controls, 0, controls, height};
  return layout;
}

glm::ivec2 window_size_for_view(int view_width, int view_height) {
  return {view_width + view_height / 3 + kControlsWidth, view_height};
}

SliceGeometry slice_geometry(SliceAxis axis, const Rect& panel, const glm::dvec3& extent) {
  SliceGeometry g;
  g.fixed = int(axis);
  g.u = axis == SliceAxis::sagittal ? 1 : 0;
  g.v = axis == SliceAxis::axial ? 1 : 2;
  // The largest picture of the slice's aspect that fits the panel, centred.
  const double scale = std::min(panel.width / extent[g.u], panel.height / extent[g.v]);
  const int w = std::max(1, int(std::lround(extent[g.u] * scale)));
  const int h = std::max(1, int(std::lround(extent[g.v] * scale)));
  g.image = {panel.x + (panel.width - w) / 2, panel.y + (panel.height - h) / 2, w, h};
  return g;
}

std::optional<glm::dvec2> slice_coordinates(const SliceGeometry& geometry, glm::dvec2 p) {
  const Rect& r = geometry.image;
  if (!r.contains(p)) return std::nullopt;
  // v runs up the picture, framebuffer y runs down.
  return glm::dvec2((p.x - r.x) / r.width, 1.0 - (p.y - r.y) / r.height);
}

}  // namespace lamina
