// The reconstruction kernels of the splat mode (GL-free, so they are tested
// on their own).
//
// With sheet buffers (the default, render/splat.h) every voxel is SPEC 1's
// trilinear kernel, the tent prod_a max(0, 1 - |u_a|) in voxel units u from
// its centre, flattened to 1 between its centre and a face of the box for the
// voxels on that face and 0 beyond the face: the kernels then sum to 1
// exactly inside the box and to 0 outside, and sum_i v_i h_i(p) is the
// clamped trilinear field itself, so a sheet sampled through them and
// classified afterwards is the reference's field in that plane. The splats
// are the data values of the voxels at the corners of the cells (of the
// clamped field, SPEC 1) that the transfer function does not make wholly
// transparent, eight to a splat (FieldBlock): a point in such a cell
// receives all eight of its corners, and a point whose kernels do not sum to
// 1 lies in a transparent cell.
//
// Composited whole (classic Westover, for comparison), every voxel is a
// classified, truncated 3D Gaussian: standard deviation kSplatSigma
// voxel spacings along each axis, cut off where its Mahalanobis radius
// reaches kSplatRadius (an ellipsoid of radius 3 sigma = 1.95 voxels along
// each axis), scaled so that it integrates to the voxel's volume
// sx * sy * sz. The kernels then sum to 1 +- 1% anywhere inside a lattice
// and their footprints (line integrals) to 1 +- 0.3%, so a region of
// constant extinction tau splats to tau along any ray: sigma = 0.65 is the
// narrowest Gaussian with so small a ripple at this radius (the footprints of
// 0.6 ripple by +-0.8%; of 0.7, cut at 2.5 sigma, by +-1.7%).
//
// In a frame where the view is the third axis, a Gaussian of covariance V
// factors as the footprint's 2D Gaussian of covariance A (V's image-plane
// block) times a 1D Gaussian in depth of mean b^T A^-1 u and variance
// s^2 = V_zz - b^T A^-1 b (b = V's image/depth column). In those units the
// Mahalanobis radius is r^2 + zeta^2 (r: of u under A; zeta: the depth offset
// over s), so the truncated kernel integrated over depth up to zeta is
//   T(r, zeta) = (2 pi)^-1/2 / P3 * integral_{-inf}^{zeta} exp(-(r^2 + z^2) / 2) [r^2 + z^2 <= R^2] dz
//              = exp(-r^2 / 2) / P3 * (Phi(min(zeta, m)) - Phi(-m)),  m = sqrt(R^2 - r^2),
// P3 = P(chi^2_3 <= R^2) the mass inside the cut-off, and the kernel's
// integral along a ray through offset u over the depths [z0, z1] is
//   volume * (T(r, zeta1) - T(r, zeta0)) / (2 pi sqrt(det A)).
// The table holds T; T(r, R) is the whole footprint.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <cstdint>
#include <vector>

#include "lamina/transfer/transfer_table.h"
#include "lamina/volume/volume.h"

namespace lamina {

inline constexpr double kSplatSigma = 0.65;   // voxel spacings, along each axis
inline constexpr double kSplatRadius = 3.0;   // Mahalanobis cut-off, in standard deviations

// P(chi^2_3 <= radius^2): the unit 3D Gaussian's mass inside the radius.
double gaussian_mass_inside(double radius);

// T(r, zeta) of the kernel cut off at kSplatRadius, as above.
double integrated_kernel(double r, double zeta);

// T sampled on a grid: entry (i, j) at r_i = i R / (radial - 1) and
// zeta_j = -R + 2 R j / (depth - 1), row-major by j (one row per depth).
struct KernelTable {
  int radial = 0;
  int depth = 0;
  std::vector<float> values;
};
KernelTable make_kernel_table(int radial, int depth);

// A kernel's footprint on screen from its covariance V in (pixel x, pixel y,
// camera depth Z) (the camera-axes covariance mapped by the projection's
// Jacobian J, splat.vert.glsl): what the fragment shader needs at an offset o
// in pixels from the footprint's centre.
struct ScreenFootprint {
  glm::dvec3 conic{0.0};        // A^-1 as (xx, xy, yy): r^2 = o^T A^-1 o
  glm::dvec2 depth_slope{0.0};  // A^-1 b: the depth profile's mean moves by dot(depth_slope, o)
  double depth_sigma = 0;       // sqrt(V_zz - b^T A^-1 b)
  double weight = 0;            // voxel volume |det J| / (2 pi sqrt(det A)): times extinction and T
  glm::dvec2 half_size{0.0};    // the screen-aligned quad around r <= kSplatRadius
};
ScreenFootprint screen_footprint(const glm::dmat3& v, double det_j, double voxel_volume);

// Eight voxels' trilinear kernels drawn as one splat: the 2 x 2 x 2 block of
// voxels from `origin` (voxel indices, even) and their data values, entry
// dx + 2 dy of values[dz]; voxels past the volume's far faces (odd dims) have
// no kernel. One splat per block draws and blends once where eight would.
struct FieldBlock {
  glm::vec3 origin{0.0f};
  glm::vec4 values[2] = {glm::vec4(0.0f), glm::vec4(0.0f)};
};

// The blocks holding a voxel at a corner of a cell (of the clamped field,
// SPEC 1) whose range of data values the table maps to a non-zero extinction
// anywhere, in block order. Their other voxels come along with their true
// values: an extra kernel completes more cells, never changes the field.
std::vector<FieldBlock> field_blocks(const Volume& volume, const std::vector<float>& values,
                                     const TransferTable& table);

// The number of voxels (kernels) in `blocks` of `volume`.
int64_t block_kernels(const Volume& volume, const std::vector<FieldBlock>& blocks);

// The trilinear kernel of voxel `index` of a volume of `dims` at point p
// (voxel units: voxel i's centre is at i + 0.5): what the splat fragment
// shader evaluates.
double field_kernel(const glm::dvec3& p, const glm::ivec3& index, const glm::ivec3& dims);

// One voxel as a Gaussian kernel: centre in the volume's frame, extinction and colour
// classified by the transfer table (linearly between entries, as the GL
// modes' 1D texture does).
struct Splat {
  glm::vec3 position{0.0f};
  float extinction = 0;
  glm::vec3 color{0.0f};
};

// The voxels whose classified extinction is not 0, in voxel order; `values`
// are the volume's data values (data_values(volume)).
std::vector<Splat> classify_splats(const Volume& volume, const std::vector<float>& values, const TransferTable& table);

}  // namespace lamina
