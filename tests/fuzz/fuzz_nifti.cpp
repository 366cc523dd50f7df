// libFuzzer target: read_nifti_memory on arbitrary bytes.
#include "fuzz_limits.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return lamina::fuzz::run([&] { return lamina::read_nifti_memory(lamina::fuzz::as_text(data, size), "fuzz.nifti",
                                                                 lamina::fuzz::read_params()); },
                           "fuzz.nifti: ");
}
