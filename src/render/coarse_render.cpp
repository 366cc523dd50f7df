#include "lamina/render/coarse_render.h"

namespace lamina {

TransferFunction coarse_transfer_function(const TransferFunction& tf, const Volume& fine) {
  TransferFunction coarse = tf;
  coarse.opacity_unit_distance = opacity_unit_distance(tf, fine);
  return coarse;
}

}  // namespace lamina
