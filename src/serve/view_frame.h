// What a view asks the renderer for: the FrameParams of a ViewState at a
// quality of the interaction budget, the same on every process that draws it
// (`lamina serve`'s render thread, and each rank of `lamina-mpi serve`).
#pragma once

#include "lamina/interaction/interaction_budget.h"
#include "lamina/render/render_session.h"
#include "lamina/serve/protocol.h"
#include "lamina/volume/volume.h"

namespace lamina {

// The view's mode, camera (reduced to the quality's image size), shading,
// MIP and sample distance (state.rate samples per voxel of `volume`, times
// the quality's sample factor). Throws a usage error for parameters the mode
// cannot use (check_frame_params).
FrameParams view_frame_params(const ViewState& state, const Volume& volume, const FrameQuality& quality);

}  // namespace lamina
