// slice3d: view-aligned slices through a 3D texture (Cullip & Neumann 1993,
// Wilson et al. 1994), composited back to front.
//
// Every frame: the view direction in the volume's frame, the sample distance
// (resolve_sample_distance), the world-anchored lattice planes that cut the
// box (plan_slice_frame), their polygons as triangle fans in one vertex
// buffer, one draw call from the farthest plane to the nearest. The fragment
// shader (shaders/slice3d.frag.glsl) samples the texture, classifies with
// the transfer table and corrects opacity for its ray's real step.
#pragma once

#include <map>
#include <optional>
#include <string>

#include "gl/resources.h"
#include "render/render_target.h"
#include "render/renderer.h"
#include "render/slice_frame.h"
#include "render/transfer_texture.h"
#include "render/volume_texture.h"

namespace lamina {

class Slice3dRenderer final : public VolumeRenderer {
 public:
  explicit Slice3dRenderer(Context& context);
  ~Slice3dRenderer() override;

  RenderMode mode() const override { return RenderMode::slice3d; }
  void set_volume(const Volume& volume) override;
  void set_transfer_function(const TransferFunction& tf) override;
  FrameStats draw(const Camera& world_camera, const RenderParams& params) override;
  Image read_image() override;
  unsigned color_texture() const override { return target_.color_texture(); }

 private:
  const Program& program(const std::string& vertex, const std::string& fragment, const std::string& define);
  void draw_slices(const SliceFrame& frame, double sample_distance, const RenderParams& params, GLsizei vertices);
  void resolve_mip();
  const Texture& gradient_texture();

  Context& context_;
  Volume volume_;                     // the volume's geometry and type; voxels are not kept
  std::optional<VolumeTexture> volume_texture_;
  Texture gradient_;                  // built on the first shaded frame
  double gradient_threshold_ = 0;
  TransferTexture transfer_;
  RenderTarget target_;
  RenderTarget maximum_;              // MIP: the maximum's table coordinate before the transfer function
  Buffer vertex_buffer_;
  GLsizeiptr vertex_buffer_bytes_ = 0;
  VertexArray slice_vertices_;
  VertexArray no_vertices_;           // full-screen passes draw from gl_VertexID
  std::map<std::string, Program> programs_;
};

}  // namespace lamina
