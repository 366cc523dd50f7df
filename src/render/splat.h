// splat: footprint splatting (Westover 1990) with image-aligned sheet
// buffers (Mueller & Crawfis 1998), post-classified (Mueller, Moeller and
// Crawfis 1999, "Splatting without the blur").
//
// With sheet buffers (the default) every voxel at a corner of a cell the
// transfer function does not make transparent is SPEC 1's trilinear kernel
// (render/footprint.h), eight to a splat (a 2 x 2 x 2 block); the list is
// built on the CPU from the voxels and the transfer table, and rebuilt only
// when the transfer function changes. Each frame the blocks are sorted by
// depth (a counting sort on the world-anchored plane lattice of
// geometry/slicing.h) and the sheets, the lattice planes parallel to the
// image, are drawn front to back: every block whose support the plane cuts
// adds its kernels' weights, weighted data values and weighted slopes along
// the ray at the plane's points to a float sheet buffer (a point sprite
// around the exact cut), which then holds the clamped trilinear field and its
// derivative along each ray in that plane, exactly, inside the box and
// nothing outside it. Two sheets are kept: the slab of each ray between
// neighbouring sheets is the cubic Hermite curve through their values and
// slopes (a sheet whose neighbour lies in a transparent cell or past the box
// stands for its half of the slab with its tangent line), classified by the
// transfer function in two pieces, opacity-corrected and composited onto the
// image. The order within a sheet does not matter, so nothing pops as the
// view turns. Blocks whose cut lies in tiles of the image that are already
// opaque to within kTerminationEpsilon are not drawn (early splat
// elimination, Mueller et al. 1999), unless RenderParams::early_termination
// is off.
//
// Without them (classic Westover, for comparison) every non-transparent
// voxel is a classified, truncated Gaussian with an elliptical (EWA)
// footprint (Zwicker et al. 2001) composited whole, in order of its centre's
// depth: kernels that overlap swap order as the view turns, and colours pop.
// Gaussians whose ellipsoid reaches closer than a hundredth of the sample
// distance to a perspective eye are not drawn (their projection is singular).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lamina/gl/resources.h"
#include "lamina/render/footprint.h"
#include "lamina/render/render_target.h"
#include "lamina/render/renderer.h"
#include "lamina/render/transfer_texture.h"

namespace lamina {

struct SheetSplatting;

struct SplatParams {
  // Image-aligned sheet buffers; false composites classified Gaussian kernels
  // whole, sorted by depth (classic Westover), for comparison.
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
  // FrameStats: sample_distance is the sheet spacing, slices the sheets
  // splatted, splats the kernels drawn, triangles two per quad drawn.
  FrameStats draw(const Camera& world_camera, const RenderParams& params) override;
  Image read_image() override;
  unsigned color_texture() const override { return target_.color_texture(); }

  // The kernels of the current transfer function: with sheet buffers the
  // voxels of the blocks holding a corner of a cell it does not make
  // transparent, without them the voxels it does not make transparent.
  int64_t kernel_count() const { return params_.sheet_buffers ? field_kernels_ : int64_t(splats_.size()); }

 private:
  Context& context_;
  SplatParams params_;
  Volume volume_;                 // geometry only; the voxels live on as values_
  std::vector<float> values_;     // data values, x fastest: the list is rebuilt from them
  std::optional<TransferFunction> tf_;
  TransferTable table_;
  TransferTexture transfer_;
  std::vector<FieldBlock> field_;          // sheet buffers: trilinear kernels, eight to a block
  std::vector<FieldBlock> field_sorted_;   // this frame's, farthest first
  int64_t field_kernels_ = 0;              // the kernels in field_
  std::vector<Splat> splats_;              // without: classified Gaussians
  std::vector<Splat> sorted_;              // this frame's, farthest first
  Texture kernel_table_;
  RenderTarget target_;
  RenderTarget sheets_[2];           // sheet k goes to sheets_[k & 1]; the slab between two is composited
  Buffer instances_;
  GLsizeiptr instance_bytes_ = 0;
  VertexArray quads_;
  Texture occlusion_;
  Framebuffer occlusion_framebuffer_;
  glm::ivec2 occlusion_size_{0};
  VertexArray field_points_;
  VertexArray field_quads_;
  VertexArray no_vertices_;
  ProgramCache programs_;

  // The steps of a frame.
  void classify_kernels();
  void draw_whole_kernels(const Camera& c, double d, FrameStats& stats);
  void draw_sheets(const Camera& c, double d, bool early_termination, FrameStats& stats);
  void begin_occlusion_map(const Camera& c, int tile);
  void update_occlusion_map(const Program& occlusion, const Camera& c, int tile, const glm::ivec4& rect);
  void splat_sheet(const SheetSplatting& splatting, const Camera& c, int64_t k, double z, double scale, size_t first,
                   size_t last, const glm::ivec4& scissor, FrameStats& stats);
  void clear_sheet(int64_t k, const glm::ivec4& held);
  void composite_slab(const Program& composite, int64_t k, double z, const glm::ivec4& rect, FrameStats& stats);
};

}  // namespace lamina
