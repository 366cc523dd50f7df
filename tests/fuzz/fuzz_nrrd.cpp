// libFuzzer target: read_nrrd_memory on arbitrary bytes.
#include "fuzz_limits.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return lamina::fuzz::run([&] { return lamina::read_nrrd_memory(lamina::fuzz::as_text(data, size), "fuzz.nrrd",
                                                                 lamina::fuzz::read_params()); },
                           "fuzz.nrrd: ");
}
