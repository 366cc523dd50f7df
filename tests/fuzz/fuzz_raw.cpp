// libFuzzer target: read_raw_memory; the first 5 bytes choose the raw
// parameters (dims 1..16 each, type, byte order), the rest is the file.
#include "fuzz_limits.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 5) return 0;
  lamina::RawParams raw;
  raw.dims = {data[0] % 16 + 1, data[1] % 16 + 1, data[2] % 16 + 1};
  raw.type = lamina::VoxelType(data[3] % 7);
  raw.big_endian = data[4] & 1;
  raw.spacing = {data[4] & 2 ? 0.5 : 1.0, 1.0, data[4] & 4 ? -1.0 : 2.0};
  return lamina::fuzz::run([&] { return lamina::read_raw_memory(lamina::fuzz::as_text(data + 5, size - 5), "fuzz.raw",
                                                                raw, lamina::fuzz::read_params()); },
                           "fuzz.raw: ");
}
