// The CPU shear-warp renderer (shearwarp/shear_warp.h) behind the
// VolumeRenderer interface, so `--mode shear-warp`, the benchmarks and the
// viewer drive it like the GL modes. It needs no GL to draw; its colour
// texture is the last image, uploaded on demand (the viewer's only use of the context).
#pragma once

#include "lamina/render/image_texture.h"
#include "lamina/render/renderer.h"
#include "lamina/shearwarp/shear_warp.h"

namespace lamina {

class ShearWarpRenderer final : public VolumeRenderer {
 public:
  explicit ShearWarpRenderer(Context& context) : texture_(context) {}

  RenderMode mode() const override { return RenderMode::shear_warp; }
  void set_volume(const Volume& volume) override;
  void share_volume(std::shared_ptr<const Volume> volume) override;
  bool holds_shared_volume() const override { return shared_; }
  void set_transfer_function(const TransferFunction& tf) override { renderer_.set_transfer_function(tf); }
  FrameStats draw(const Camera& world_camera, const RenderParams& params) override;
  Image read_image() override { return image_; }
  unsigned color_texture() const override { return texture_.id(image_); }

  const ShearWarpStats& shear_warp_stats() const { return renderer_.stats(); }

 private:
  ShearWarp renderer_;
  bool shared_ = false;  // the volume is the caller's (share_volume), not a copy
  Image image_;
  ImageTexture texture_;
};

// RenderParams as the shear-warp renderer reads them (a usage error for preintegrated).
ShearWarpParams shear_warp_params(const RenderParams& params);
// A shear-warp frame's work as FrameStats: sample_distance, slices, samples.
FrameStats frame_stats(const ShearWarpStats& stats);

}  // namespace lamina
