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
#include <glm/vec2.hpp>

#include "lamina/render/renderer.h"

namespace lamina {

struct HostFrameParams {
  Camera camera;       // world camera; width x height is the host's viewport
  RenderParams render;
  // The host's clip space to world (inverse of projection * view), to turn
  // its depth buffer into depths along camera.forward.
  glm::dmat4 clip_to_world{1.0};
  // Whole pixels by which the host's projection moves the camera's view
  // (IceT's floating viewport, in a parallel ParaView): the frame's pixel q
  // lands on the host's viewport pixel q + pixel_shift.
  glm::ivec2 pixel_shift{0};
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
  // A part of a volume, for distributed rendering (a ParaView rank's piece):
  // `whole` is the volume's geometry (its voxels unused, stored_range the
  // whole's), `samples` the whole's samples [first, first + samples->dims).
  // A frame then draws only RenderParams::owned_box, which the samples must
  // cover with the ghost voxels the frame needs (slice3d_ghost_voxels).
  void share_volume_part(const Volume& whole, std::shared_ptr<const Volume> samples, const glm::ivec3& first);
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
