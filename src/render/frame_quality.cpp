#include "lamina/render/frame_quality.h"

#include <algorithm>
#include <cmath>

namespace lamina {

Camera reduced_camera(Camera camera, const FrameQuality& quality) {
  camera.width = reduced_size(camera.width, quality);
  camera.height = reduced_size(camera.height, quality);
  return camera;
}

CameraParams reduced_camera(CameraParams camera, const FrameQuality& quality) {
  camera.width = reduced_size(camera.width, quality);
  camera.height = reduced_size(camera.height, quality);
  return camera;
}

RenderParams reduced_sampling(RenderParams params, const Volume& volume, double sample_factor) {
  if (sample_factor == 1) return params;
  if (params.slices > 0) {
    params.slices = std::max<int64_t>(1, std::llround(double(params.slices) / sample_factor));
  } else {
    const glm::dvec3 s = volume.spacing;
    const double base = params.sample_distance > 0 ? params.sample_distance : 0.5 * std::min({s.x, s.y, s.z});
    params.sample_distance = base * sample_factor;
  }
  return params;
}

}  // namespace lamina
