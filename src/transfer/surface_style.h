// How an isosurface is drawn inside (or instead of) the volume, the same way
// by every renderer that draws it (docs/spec.md section 3, "Isosurfaces"):
//
//   SurfaceStyle surface;
//   surface.isovalues = {500};            // the trilinear interpolant's level sets
//   surface.color = {0.9, 0.85, 0.75};
//   check_surface_style(surface, volume); // throws for an isovalue outside the data
//
// The surface is opaque and lit by the headlight of the volume's shading
// (SPEC 3, ShadingParams) on both of its sides: a ray ends where it first
// meets the surface, the samples in front blend over the surface's colour and
// those behind are hidden.
#pragma once

#include <glm/vec3.hpp>
#include <vector>

#include "lamina/transfer/shading.h"
#include "lamina/volume/volume.h"

namespace lamina {

struct SurfaceStyle {
  std::vector<double> isovalues;      // data values (after the file's rescale); empty: no surface
  glm::dvec3 color{0.93, 0.88, 0.78};  // linear RGB, every isovalue's
  bool volume = true;                 // false: the surface alone (`lamina render --mode surface`)

  bool drawn() const { return !isovalues.empty(); }
};

// The surface's colour where its unit normal makes |n.l| = n_dot_l with the
// headlight: SPEC 3's Blinn-Phong, c (ka + kd |n.l|) + ks |n.l|^p. The
// absolute value lights both sides, so a surface the box cuts open shows its
// inside lit as its outside.
glm::dvec3 shade_surface(const glm::dvec3& color, double n_dot_l, const ShadingParams& shading);

// Throws a usage error (flag "--iso") for an isovalue that is not finite or a
// colour outside [0, 1], and a bad-input error naming volume.source for an
// isovalue outside the volume's data range (no surface can cross it).
void check_surface_style(const SurfaceStyle& style, const Volume& volume);

}  // namespace lamina
