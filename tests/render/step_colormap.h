// Shared by the step colour-map tests (step_colormap_test.cpp, and the
// ParaView presets' own Step maps in paraview_presets_test.cpp).
#pragma once

#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/volume.h"

namespace lamina::test {

// Values 0 to 1000 along x, constant along y and z (f32).
Volume step_ramp_volume();

// Seen along z (the default view, 96x96) every ray meets one value: every lit
// pixel of the reference and of each GL mode that classifies values must be
// one of tf's step colours, and each GL image the reference's.
void expect_steps_stay_steps(const Volume& volume, const TransferFunction& tf);

}  // namespace lamina::test
