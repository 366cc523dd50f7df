// The CPU reference renderer (reference/reference.h) behind the
// VolumeRenderer interface, so `--mode reference`, the benchmarks and the
// viewer drive it like the GL modes. Its colour texture is the last image
// uploaded on demand.
#pragma once

#include <optional>

#include "lamina/gl/resources.h"
#include "lamina/render/renderer.h"

namespace lamina {

class ReferenceRenderer final : public VolumeRenderer {
 public:
  explicit ReferenceRenderer(Context& context) : context_(context) {}
  ~ReferenceRenderer() override;

  RenderMode mode() const override { return RenderMode::reference; }
  void set_volume(const Volume& volume) override { volume_ = volume; }
  void set_transfer_function(const TransferFunction& tf) override { tf_ = tf; }
  FrameStats draw(const Camera& world_camera, const RenderParams& params) override;
  Image read_image() override { return image_; }
  unsigned color_texture() const override;

 private:
  Context& context_;
  std::optional<Volume> volume_;   // the CPU renderer samples the voxels, so it keeps them
  std::optional<TransferFunction> tf_;
  Image image_;
  mutable Texture texture_;
  mutable bool texture_current_ = false;
};

}  // namespace lamina
