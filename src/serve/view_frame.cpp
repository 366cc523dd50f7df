#include "lamina/serve/view_frame.h"

#include <algorithm>

#include "lamina/render/frame_quality.h"

namespace lamina {

FrameParams view_frame_params(const ViewState& state, const Volume& volume, const FrameQuality& quality) {
  FrameParams p;
  p.mode = parse_render_mode(state.mode, "mode");
  p.camera = reduced_camera(state.camera, quality);
  p.render.shading = state.shading;
  p.render.mip = state.mip;
  // 2 samples a voxel is the renderers' own default (sample distance 0), as `lamina render` leaves it.
  const glm::dvec3 s = volume.spacing;
  if (state.rate != 2) p.render.sample_distance = std::min({s.x, s.y, s.z}) / state.rate;
  p.render = reduced_sampling(p.render, volume, quality.sample_factor);
  check_frame_params(p);
  return p;
}

}  // namespace lamina
