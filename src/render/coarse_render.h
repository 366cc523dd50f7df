// Drawing a volume's coarse level (paging/coarse_level.h) so that it looks
// like a blurred copy of the fine image, never a differently placed or
// differently dense one: the same camera (the boxes are the same, so
// make_volume_camera gives the same camera for either), the same transfer
// function with its opacity unit distance pinned to the fine volume's (the
// default, the smallest spacing, would double with a 2x coarse level and
// halve every opacity), and the same RenderParams: the default sampling
// (2 planes per voxel) then means per coarse voxel, a sample distance or
// slice count the user set stays as set.
#pragma once

#include "lamina/render/renderer.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/volume.h"

namespace lamina {

TransferFunction coarse_transfer_function(const TransferFunction& tf, const Volume& fine);
}  // namespace lamina
