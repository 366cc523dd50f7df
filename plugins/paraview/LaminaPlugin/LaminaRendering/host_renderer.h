// lamina's slice3d drawing into a host program's framebuffer (ParaView's),
// in the host's own GL context. GL-free header: the VTK side includes it
// beside VTK's GL headers, which cannot meet glad's.
//
// A frame: the host's GL state is saved; the host's depth buffer (opaque
// geometry it drew) becomes each pixel's ray end (RenderParams::
// ray_end_texture); slice3d renders into its own target; the frame is
// blended "over" the host's framebuffer in its viewport; the host's state is
// restored, so the host's cached view of it stays true.
#pragma once

#include <memory>
#include <string>

#include <glm/mat4x4.hpp>

#include "lamina/render/renderer.h"

namespace lamina {

struct HostFrameParams {
  Camera camera;       // world camera; width x height is the host's viewport
  RenderParams render;
  // The host's clip space to world (inverse of projection * view), to turn
  // its depth buffer into depths along camera.forward.
  glm::dmat4 clip_to_world{1.0};
  bool end_rays_at_host_depth = true;
};

class HostVolumeRenderer {
 public:
  // Adopts the GL context current on this thread (gl/context.h,
  // adopt_current_context); throws a lamina Error when it cannot serve
  // (no context, no 3.3 core).
  HostVolumeRenderer();
  ~HostVolumeRenderer();
  HostVolumeRenderer(const HostVolumeRenderer&) = delete;
  HostVolumeRenderer& operator=(const HostVolumeRenderer&) = delete;

  void share_volume(std::shared_ptr<const Volume> volume);
  void set_transfer_function(const TransferFunction& tf);
  // Renders and composites into the host's current draw framebuffer and viewport.
  FrameStats draw(const HostFrameParams& params);
  // "GL 4.5 (Core Profile) Mesa ..., llvmpipe ... through GLX", for messages.
  std::string describe_context() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lamina
