// Sort-last compositing of the ranks' partial images with IceT over MPI.
//
// Every rank renders its own box of the volume into a premultiplied RGBA
// float image of the whole frame (transparent black where it has nothing);
// IceT composites them on rank 0:
// - emission-absorption: ICET_COMPOSITE_MODE_BLEND with ICET_ORDERED_COMPOSITE
//   in the view's front-to-back rank order (distributed/decomposition.h) and
//   a strategy that honours it (REDUCE; SPLIT and VTREE silently ignore the
//   order). IceT's blend is premultiplied "over", C = C_front + (1 - A_front)
//   C_back, which is how each rank composited its own slabs.
// - MIP: the maximum along a ray over all ranks is the maximum of the ranks'
//   maxima, so each rank sends its resolved colour c(m) a(m) with a depth
//   that falls as its maximum m rises, and ICET_COMPOSITE_MODE_Z_BUFFER keeps
//   the colour of the nearest depth: the rank with the largest m (see
//   mip_depth for why no two maxima can swap order).
// The background is added afterwards, on rank 0, as SPEC 5 says.
#pragma once

#include <mpi.h>

#include <vector>

#include "lamina/geometry/box.h"
#include "lamina/geometry/camera.h"
#include "lamina/image/image.h"

namespace lamina {

// A rank's part of the frame: the pixels [x0, x1) x [y0, y1) (row 0 at the
// top) that its box can cover; IceT treats the rest as empty.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// The pixels `box` (in the camera's frame) can cover, with a pixel of margin
// for the slab polygons' conservative growth; the whole frame when a corner
// is at or behind a perspective eye.
PixelRect covered_pixels(const Camera& camera, const Box& box);

struct CompositeStats {
  double composite_ms = 0;  // IceT's own compositing time on this rank
  double total_ms = 0;      // the whole call, waiting for the other ranks included
};

class IcetCompositor {
 public:
  // An IceT context over `comm` (every rank of it must create one).
  explicit IcetCompositor(MPI_Comm comm);
  ~IcetCompositor();
  IcetCompositor(const IcetCompositor&) = delete;
  IcetCompositor& operator=(const IcetCompositor&) = delete;

  // Blends every rank's `partial` (all of one size) in `front_to_back`
  // order. Returns the composite on rank 0 and an empty image elsewhere.
  Image composite_blend(const Image& partial, const PixelRect& covered, const std::vector<int>& front_to_back,
                        CompositeStats* stats = nullptr);
  // MIP: `colour` is the rank's resolved MIP image and `maximum` its
  // Slice3dRenderer::read_mip_maximum (r: the maximum, a: 1 where a ray met
  // a sample). Returns, on rank 0, each pixel's colour from the rank with
  // the largest maximum.
  Image composite_maximum(const Image& colour, const Image& maximum, const PixelRect& covered,
                          CompositeStats* stats = nullptr);

 private:
  Image composite(const std::vector<float>& colour_rows_up, const std::vector<float>* depth_rows_up, int width,
                  int height, const PixelRect& covered, CompositeStats* stats);

  MPI_Comm comm_;
  void* communicator_ = nullptr;  // IceTCommunicator
  void* context_ = nullptr;       // IceTContext
};

// The depth IceT's Z-buffer mode compares for a MIP maximum m in [0, 1]:
// non-negative floats order as their bit patterns do, so mirroring the bits
// of m within the floats below 1 gives a depth in [0, 1) that is strictly
// smaller for every larger m (1 itself shares its depth with the float just
// below it). IceT takes depth 1 for "no sample".
float mip_depth(float maximum);

}  // namespace lamina
