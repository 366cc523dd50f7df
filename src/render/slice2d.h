// slice2d: axis-aligned slices through stacks of 2D textures (Cabral et al.
// 1994's fallback, with Rezk-Salama et al. 2000's interpolated intermediate
// slices), composited back to front. Needs no 3D texture, so it renders
// volumes past GL_MAX_3D_TEXTURE_SIZE (slice3d pages those).
//
// Every frame: the axis with the largest component of the view direction in
// the volume's frame picks the stack (render/texture_stack.h; each built the
// first time a view needs it). Planes perpendicular to that axis sit on the
// world-anchored lattice of geometry/slicing.h at multiples of the sample
// distance, so --slices above the voxel count adds planes between the
// samples. The fragment shader (shaders/slice2d.frag.glsl) samples the two
// layers around its plane bilinearly and mixes them linearly (trilinear, as
// SPEC 1 asks), classifies with the transfer table and corrects opacity for
// the distance its ray travels between planes, d / |cos theta| per fragment,
// with the first and last plane of a ray reaching to the box (the exact chord
// weighting of slice3d), so brightness does not jump when the stack switches.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>

#include "lamina/gl/resources.h"
#include "lamina/render/render_target.h"
#include "lamina/render/renderer.h"
#include "lamina/render/texture_stack.h"
#include "lamina/render/transfer_texture.h"

namespace lamina {

// The stack for a view direction in the volume's frame: the axis of its
// largest component (the lower axis on a tie).
int stack_axis(const glm::dvec3& forward);

class Slice2dRenderer final : public VolumeRenderer {
 public:
  explicit Slice2dRenderer(Context& context);
  ~Slice2dRenderer() override;

  RenderMode mode() const override { return RenderMode::slice2d; }
  void set_volume(const Volume& volume) override;
  void set_transfer_function(const TransferFunction& tf) override;
  FrameStats draw(const Camera& world_camera, const RenderParams& params) override;
  Image read_image() override;
  unsigned color_texture() const override { return target_.color_texture(); }

  // Whether the stack along `axis` (0, 1, 2) has been built.
  bool has_stack(int axis) const { return stacks_[size_t(axis)].has_value(); }
  // GL texture memory of the stacks built so far (volume and gradient stacks).
  int64_t stack_bytes() const;

 private:
  const TextureStack& volume_stack(int axis);
  const TextureStack& gradient_stack(int axis);

  Context& context_;
  Volume volume_;   // with its voxels: the stacks are built on demand
  std::array<std::optional<TextureStack>, 3> stacks_;
  std::array<std::optional<TextureStack>, 3> gradient_stacks_;
  double gradient_threshold_ = 0;
  TransferTexture transfer_;
  RenderTarget target_;
  RenderTarget maximum_;   // MIP: the maximum's table coordinate before the transfer function
  Buffer vertex_buffer_;
  GLsizeiptr vertex_buffer_bytes_ = 0;
  VertexArray slice_vertices_;
  VertexArray no_vertices_;
  ProgramCache programs_;
};

}  // namespace lamina
