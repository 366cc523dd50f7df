// splat: footprint splatting (Westover 1990) with elliptical (EWA) footprints
// (Zwicker et al. 2001) and image-aligned sheet buffers (Mueller & Crawfis
// 1998).
//
// Every voxel whose classified extinction is not 0 is a truncated Gaussian
// kernel (render/footprint.h); the list is built on the CPU from the voxels
// and the transfer table, and rebuilt only when the transfer function
// changes, so transparent voxels are never drawn. Each frame the kernels are
// sorted by depth (a counting sort on the world-anchored plane lattice of
// geometry/slicing.h) and drawn as instanced screen-aligned quads that cover
// their ellipse: the kernel's covariance diag((sigma s)^2), rotated into the
// camera and mapped with the Jacobian of the projection at its centre (the
// local affine approximation of EWA, exact for an orthographic camera), gives
// the footprint's 2D covariance in pixels and the depth profile along each
// ray, which the fragment shader looks up in the integrated-kernel table.
//
// With sheet buffers (the default) the space is cut into slabs between the
// lattice planes, parallel to the image: for each slab from back to front,
// every kernel that reaches into it adds the part of its integral inside the
// slab (extinction, and colour times extinction) to a float sheet buffer, and
// the sheet is composited onto the image with alpha = 1 - exp(-D) and the
// extinction-weighted mean colour. Without them, each kernel is composited
// whole, in order of its centre's depth: kernels that overlap swap order as
// the view turns, and colours pop.
//
// Kernels whose ellipsoid reaches closer than a hundredth of the sample
// distance to a perspective eye are not drawn (their projection is singular);
// a camera inside the volume sees everything beyond them.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gl/resources.h"
#include "render/footprint.h"
#include "render/render_target.h"
#include "render/renderer.h"

namespace lamina {

struct SplatParams {
  // Image-aligned sheet buffers; false composites each kernel whole, sorted
  // by depth (classic Westover), for comparison.
  bool sheet_buffers = true;
};

class SplatRenderer final : public VolumeRenderer {
 public:
  explicit SplatRenderer(Context& context, const SplatParams& params = {});
  ~SplatRenderer() override;

  RenderMode mode() const override { return RenderMode::splat; }
  void set_volume(const Volume& volume) override;
  // Rebuilds the kernel list when `tf` differs from the last one.
  void set_transfer_function(const TransferFunction& tf) override;
  // FrameStats: sample_distance is the sheet thickness, slices the sheets
  // composited, splats the kernels drawn, triangles two per quad drawn.
  FrameStats draw(const Camera& world_camera, const RenderParams& params) override;
  Image read_image() override;
  unsigned color_texture() const override { return target_.color_texture(); }

  // The kernels of the current transfer function (the voxels it does not make transparent).
  int64_t kernel_count() const { return int64_t(splats_.size()); }

 private:
  Context& context_;
  SplatParams params_;
  Volume volume_;                 // geometry only; the voxels live on as values_
  std::vector<float> values_;     // data values, x fastest: the list is rebuilt from them
  std::optional<TransferFunction> tf_;
  TransferTable table_;
  std::vector<Splat> splats_;
  std::vector<Splat> sorted_;     // this frame's kernels, back to front
  Texture kernel_table_;
  RenderTarget target_;
  RenderTarget sheet_;
  Buffer instances_;
  GLsizeiptr instance_bytes_ = 0;
  VertexArray quads_;
  VertexArray no_vertices_;
  ProgramCache programs_;
};

}  // namespace lamina
