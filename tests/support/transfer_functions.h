// Transfer functions the tests and benchmarks share (GL-free): one scene,
// one definition.
#pragma once

#include "lamina/transfer/transfer_function.h"

namespace lamina::test {

// The engine as it is usually shown: air clear, the cast block translucent,
// the densest metal brighter and denser (a smooth ramp, no needle peaks).
inline TransferFunction engine_tf() {
  TransferFunction tf;
  tf.name = "engine";
  tf.colors = {ColorPoint{0, {0.0, 0.0, 0.0}}, ColorPoint{80, {0.55, 0.35, 0.2}},
               ColorPoint{150, {0.85, 0.75, 0.6}}, ColorPoint{255, {1.0, 1.0, 1.0}}};
  tf.opacities = {OpacityPoint{0, 0.0}, OpacityPoint{70, 0.0}, OpacityPoint{120, 0.06}, OpacityPoint{200, 0.2},
                  OpacityPoint{255, 0.4}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

// The engine's metal, opaque: most rays end in the first few voxels of it.
inline TransferFunction metal_tf() {
  TransferFunction tf;
  tf.name = "metal";
  tf.colors = {ColorPoint{0, {0.3, 0.3, 0.35}}, ColorPoint{150, {0.75, 0.7, 0.65}}, ColorPoint{255, {1.0, 1.0, 1.0}}};
  tf.opacities = {OpacityPoint{0, 0.0}, OpacityPoint{90, 0.0}, OpacityPoint{130, 0.9}, OpacityPoint{255, 1.0}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

// Vessels of the aneurism: clear below `from`, red to white above.
inline TransferFunction vessel_tf(double from = 60) {
  TransferFunction tf;
  tf.name = "vessels";
  tf.colors = {ColorPoint{0, {0.6, 0.1, 0.1}}, ColorPoint{from + 60, {0.9, 0.4, 0.3}}, ColorPoint{255, {1.0, 1.0, 0.9}}};
  tf.opacities = {OpacityPoint{0, 0.0}, OpacityPoint{from, 0.0}, OpacityPoint{from + 60, 0.3}, OpacityPoint{255, 0.8}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

// Never opaque enough for early termination (alpha stays below 1 - 1/4096),
// so images of it differ only by float rounding; clear below `clear_to`, so
// some bricks and pages are empty.
inline TransferFunction translucent_tf(double clear_to) {
  TransferFunction tf;
  tf.name = "translucent";
  tf.colors = {ColorPoint{0, {0.2, 0.3, 0.9}}, ColorPoint{140, {0.9, 0.6, 0.2}}, ColorPoint{255, {1.0, 1.0, 0.8}}};
  tf.opacities = {OpacityPoint{0, 0.0}, OpacityPoint{clear_to, 0.0}, OpacityPoint{160, 0.08}, OpacityPoint{255, 0.15}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

// On the Marschner-Lobb phantom's [0, 1]: clear below 0.45, blue to yellow
// to red, the opacity rising to `mid` at 0.7 and `top` at 1.
inline TransferFunction phantom_band_tf(double mid, double top) {
  TransferFunction tf;
  tf.colors = {ColorPoint{0.0, {0.1, 0.2, 0.9}}, ColorPoint{0.5, {0.9, 0.9, 0.3}}, ColorPoint{1.0, {0.9, 0.2, 0.1}}};
  tf.opacities = {OpacityPoint{0.0, 0.0}, OpacityPoint{0.45, 0.0}, OpacityPoint{0.7, mid}, OpacityPoint{1.0, top}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

// On a Gaussian blob's [0, 1]: blue to orange, the opacity a ramp to 0.5.
inline TransferFunction blob_ramp_tf() {
  TransferFunction tf;
  tf.colors = {ColorPoint{0.0, {0.2, 0.3, 0.9}}, ColorPoint{1.0, {1.0, 0.6, 0.2}}};
  tf.opacities = {OpacityPoint{0.0, 0.0}, OpacityPoint{1.0, 0.5}};
  tf.opacity_unit_distance = 1.0;
  return tf;
}

}  // namespace lamina::test
