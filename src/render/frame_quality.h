// How a frame of an interaction-budget quality (interaction/interaction_budget.h)
// is drawn: a smaller camera of the same view, and a longer sample distance.
#pragma once

#include "lamina/geometry/camera.h"
#include "lamina/interaction/interaction_budget.h"
#include "lamina/render/renderer.h"
#include "lamina/volume/volume.h"

namespace lamina {

// The same view at width / image_divisor x height / image_divisor.
Camera reduced_camera(Camera camera, const FrameQuality& quality);
CameraParams reduced_camera(CameraParams camera, const FrameQuality& quality);

// The sample distance times `sample_factor`, in the volume's terms: --slices N
// becomes N / factor, --sample-distance D becomes D * factor, and the
// default (2 slices per voxel of `volume`) that distance times the factor.
// A coarse level is drawn with the full volume's: its own default is already
// coarse_factor times longer, so sample_factor includes it.
RenderParams reduced_sampling(RenderParams params, const Volume& volume, double sample_factor);

}  // namespace lamina
