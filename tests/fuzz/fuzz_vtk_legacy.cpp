// libFuzzer target: read_vtk_legacy_memory on arbitrary bytes.
#include "fuzz_limits.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return lamina::fuzz::run([&] { return lamina::read_vtk_legacy_memory(lamina::fuzz::as_text(data, size), "fuzz.vtk",
                                                                       lamina::fuzz::read_params()); },
                           "fuzz.vtk: ");
}
