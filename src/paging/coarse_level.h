// The coarse level (GL-free): a downsampled copy of a volume that the viewer
// draws while the camera is dragged and while the full-resolution textures
// are still being uploaded.
//
// Coarse sample I (per axis) is the box-filtered average of the fine samples
// over its cell: with D fine samples and C = ceil(D / f) coarse ones, the
// coarse cell [I, I + 1) * D / C (in fine voxels) weighs each fine sample by
// the length of its own cell [i, i + 1) inside it. Where f divides D that is
// the plain mean of the f fine samples, with the coarse sample at their
// centre; where it does not, the coarse voxels are slightly narrower than f
// fine ones. Either way the coarse spacing is D * spacing / C, so the coarse
// volume has the fine volume's box, origin and direction, and every coarse
// sample sits at the centre of the fine samples it averages.
//
// Integer types are rounded to the nearest integer (the coarse level keeps
// the fine texel format and its 1 / f^3 of the bytes), f32 stays f32. The
// stored range is the fine volume's, so a transfer function placed on either
// gives the same table.
#pragma once

#include "lamina/common/progress.h"
#include <string>

#include "lamina/volume/readers.h"
#include "lamina/volume/volume.h"

namespace lamina {

// Above this many voxels a volume gets a coarse level.
inline constexpr int64_t kCoarseLevelMinVoxels = int64_t(1) << 24;
// The coarse level aims at no more voxels than this (about 320^3).
inline constexpr int64_t kCoarseLevelTargetVoxels = int64_t(1) << 25;

// The downsampling factor a volume of `dims` gets: 1 (none) up to
// kCoarseLevelMinVoxels, else the smallest of 2, 4, 8, 16 whose coarse level
// has at most kCoarseLevelTargetVoxels.
int coarse_level_factor(const glm::ivec3& dims);

struct CoarseLevelParams {
  int factor = 2;       // fine samples per coarse sample along each axis (>= 2)
  ProgressFn progress;  // "coarse level", by coarse z-layers done
};

// The coarse dims of `dims` for `factor`: ceil(dims / factor).
glm::ivec3 coarse_level_dims(const glm::ivec3& dims, int factor);

// The coarse level of `volume`, in one streaming pass over volume.voxels, a
// few z-layers at a time (nothing is copied but one row at a time). Throws a
// bad-input error when the voxel buffer does not match the dims.
// A volume left in its chunks (Volume::chunks) is read a slab of fine
// z-layers at a time, through the chunk cache.
Volume make_coarse_level(const Volume& volume, const CoarseLevelParams& params);

// The world size of a pixel at the point `camera` (world space) looks at.
double pixel_footprint(const Camera& camera);
// Whether a far view draws `level`, a lower level of the file's pyramid in
// the full resolution's box, instead of the full resolution: a pixel at the
// point looked at covers at least one of its voxels (its smallest spacing),
// so what the full resolution adds is finer than a pixel. The rule of
// `lamina render`'s level (pyramid_level_for_spacing).
bool far_view_draws_level(const Camera& camera, const Volume& level);

// The coarse level of `volume`, read from `path` with `read`: the file's own
// lower level where its pyramid has one within coarse_level_dims(volume.dims,
// params.factor) (OME-Zarr; read whole, and given the fine volume's box and
// stored range, as make_coarse_level's), else make_coarse_level. `level`
// hears the pyramid level read (0: built from the full resolution).
Volume coarse_level_from_file(const Volume& volume, const std::string& path, const ReadParams& read,
                              const CoarseLevelParams& params, int* level = nullptr);

}  // namespace lamina
