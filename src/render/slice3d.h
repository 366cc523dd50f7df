// slice3d: view-aligned slices through a 3D texture (Cullip & Neumann 1993,
// Wilson et al. 1994), drawn as slabs.
//
// Every frame: the view direction in the volume's frame, the sample distance
// (resolve_sample_distance), the world-anchored lattice planes that cut the
// box (plan_slice_frame), and their slabs (geometry/slabs.h): runs of
// planes_per_slab planes, one polygon per slab and box, in one vertex
// buffer. For each pixel of a slab polygon the fragment shader
// (shaders/slice3d.frag.glsl) takes its ray's samples on those planes inside
// the box, classifies them with the transfer table (or the pre-integration
// table), corrects opacity for the ray's real step, composites them in
// registers and blends once. One fragment and one blend per plane, the
// textbook way, costs about twice as much on llvmpipe for the same image.
//
// What a frame skips (RenderParams::skip_empty_space, early_termination):
// - Empty space: the volume is cut into bricks (geometry/bricks.h) whose
//   value ranges are found once per volume; a brick whose range is
//   transparent for the transfer function (OpacityPrefix, O(1)) or that lies
//   outside the view frustum is not drawn. The rest are merged into rows
//   along the axis nearest the image's horizontal (row_axis) and sorted
//   front to back (sort_rows_front_to_back); every sample
//   belongs to one box, so skipping changes which samples are taken only
//   where they are transparent, and the image only by float rounding.
// - Early ray termination: the slabs are composited front to back ("under")
//   and every termination_interval planes a full-screen pass writes depth 0
//   where the accumulated opacity exceeds 1 - kTerminationEpsilon; the depth
//   test then rejects later fragments there before they are shaded; within
//   a slab, a ray stops once the slab alone makes it that opaque. What a
//   terminated pixel leaves out is at most (1 - A) <= epsilon per channel
//   (premultiplied colour never exceeds opacity).
// - Work a scene does not ask for: the gradient texture is built on the first
//   shaded frame, the pre-integration table only for --preintegrated (and
//   again only when the transfer function or the sample distance changes),
//   the transfer table only when the function changes.
//
// FrameStats: bricks_total is the grid's brick count, bricks_drawn those
// drawn (all of them without skipping); slabs the slab polygons;
// fragments_shaded the slab fragments that passed the depth test (a
// GL_SAMPLES_PASSED query). With RenderParams::count_samples, samples counts
// the ray samples taken (an atomic counter; early fragment tests keep
// terminated pixels uncounted) and samples_skipped what a frame without
// skipping or termination takes beyond them (the whole box's cross-sections
// in pixels, exact but for the polygons' edges).
#pragma once

#include <map>
#include <optional>
#include <string>

#include "geometry/bricks.h"
#include "gl/resources.h"
#include "render/render_target.h"
#include "render/renderer.h"
#include "render/slice_frame.h"
#include "render/transfer_texture.h"
#include "render/volume_texture.h"
#include "transfer/preintegration.h"

namespace lamina {

// Pixels whose accumulated opacity exceeds 1 - epsilon are terminated: the
// image differs from compositing every plane by at most epsilon per channel,
// a sixteenth of an 8-bit step.
inline constexpr double kTerminationEpsilon = 1.0 / 4096.0;

struct Slice3dOptions {
  int brick_size = 8;               // voxels per brick side for empty-space skipping
  int planes_per_slab = 64;         // lattice planes one fragment composites (geometry/slabs.h)
  int termination_interval = 64;    // planes between early-termination passes (whole slabs)
};

class Slice3dRenderer final : public VolumeRenderer {
 public:
  explicit Slice3dRenderer(Context& context, const Slice3dOptions& options = {});
  ~Slice3dRenderer() override;

  RenderMode mode() const override { return RenderMode::slice3d; }
  void set_volume(const Volume& volume) override;
  void set_transfer_function(const TransferFunction& tf) override;
  FrameStats draw(const Camera& world_camera, const RenderParams& params) override;
  Image read_image() override;
  // After a MIP frame: per pixel, r = the maximum's transfer-table coordinate
  // and a = 1 where the ray met a sample (0: it met none), row 0 at the top.
  // Distributed MIP composites these maxima (src/distributed).
  Image read_mip_maximum();
  unsigned color_texture() const override { return target_.color_texture(); }

  // How often each lazily built table was built (tests check nothing is rebuilt needlessly).
  int gradient_builds() const { return gradient_builds_; }
  int preintegration_builds() const { return preintegration_builds_; }

 private:
  // GL occlusion queries (GL_SAMPLES_PASSED), one per draw of a frame, read
  // once the frame is submitted; deleted with the renderer.
  struct QueryPool {
    std::vector<GLuint> ids;
    QueryPool() = default;
    QueryPool(const QueryPool&) = delete;
    QueryPool& operator=(const QueryPool&) = delete;
    ~QueryPool();
    GLuint at(size_t i);  // creates queries as needed
  };

  const Texture& gradient_texture();
  void update_preintegration(double sample_distance);
  // Which bricks the transfer function leaves non-empty; a pre-integrated
  // slab also reaches the neighbours at offsets [reach_lo, reach_hi].
  struct BrickClassKey {
    int transfer_generation = -1;
    bool preintegrated = false;
    glm::ivec3 reach_lo{0};
    glm::ivec3 reach_hi{0};
    bool operator==(const BrickClassKey&) const = default;
  };
  const std::vector<uint8_t>& classify_bricks(const BrickClassKey& key);
  void use_slice_program(const SliceFrame& frame, double sample_distance, const RenderParams& params);
  void bind_termination_target(int width, int height);
  void mark_terminated_pixels(const glm::ivec4& scissor);

  Context& context_;
  Slice3dOptions options_;
  Volume volume_;                     // the volume's geometry and type; voxels are not kept
  std::optional<VolumeTexture> volume_texture_;
  Texture gradient_;                  // built on the first shaded frame
  double gradient_threshold_ = 0;
  int gradient_builds_ = 0;
  TransferTexture transfer_;
  int transfer_generation_ = 0;       // counts transfer-table rebuilds: the key of what derives from it

  // Empty-space skipping: the brick grid and ranges (per volume), the
  // classification (per transfer function and mode).
  BrickGrid grid_;
  std::vector<BrickRange> ranges_;
  std::vector<uint8_t> occupied_;
  std::optional<BrickClassKey> classified_for_;

  // Pre-integration: the table for one sample distance, its source table and texture.
  TransferTable preintegration_source_;
  OpacityPrefix preintegration_prefix_;
  Texture preintegration_texture_;
  std::optional<std::pair<int, double>> preintegrated_for_;  // (transfer generation, distance)
  int preintegration_builds_ = 0;

  RenderTarget target_;
  RenderTarget maximum_;              // MIP: the maximum's table coordinate before the transfer function
  Texture depth_;                     // early termination: depth 0 where a pixel is terminated
  Framebuffer composite_framebuffer_; // target_'s colour texture with depth_
  Framebuffer mark_framebuffer_;      // depth_ alone, for the marking pass
  int depth_width_ = 0;
  int depth_height_ = 0;
  QueryPool samples_passed_;
  Buffer sample_counter_;             // RenderParams::count_samples
  Buffer vertex_buffer_;
  GLsizeiptr vertex_buffer_bytes_ = 0;
  VertexArray slice_vertices_;
  VertexArray no_vertices_;           // full-screen passes draw from gl_VertexID
  ProgramCache programs_;
};

}  // namespace lamina
