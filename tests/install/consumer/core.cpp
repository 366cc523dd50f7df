// lamina::core alone (no GL): the reference renderer of a phantom.
#include <cstdio>

#include <lamina/reference/reference.h>
#include <lamina/volume/phantoms.h>

int main() {
  const lamina::Volume volume = lamina::make_phantom("blob");
  const lamina::TransferFunction tf = lamina::resolve_transfer_function("", volume);
  const lamina::Image image = lamina::render_reference(volume, tf, lamina::make_volume_camera(volume, {.width = 16, .height = 16}));
  std::printf("reference covered %.3f\n", lamina::covered_fraction(image));
  return lamina::covered_fraction(image) > 0 ? 0 : 1;
}
