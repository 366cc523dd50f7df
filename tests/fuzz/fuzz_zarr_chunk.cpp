// libFuzzer target: Zarr chunk decoding. The input is a .zarray (its dtype,
// chunk shape and compressor), then the stored bytes of one chunk after a
// "\n--chunk--\n" line; the chunk is decoded as the reader decodes it.
#include "fuzz_limits.h"
#include "lamina/volume/zarr.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input = lamina::fuzz::as_text(data, size);
  constexpr std::string_view kMarker = "\n--chunk--\n";
  const size_t at = input.find(kMarker);
  if (at == std::string_view::npos) return 0;
  lamina::fuzz::refuse_cleanly([&] {
    const lamina::detail::ZarrArray array = lamina::detail::parse_zarray(input.substr(0, at), "fuzz.zarr");
    // The fuzzer must not exhaust memory: chunks of 64 MiB at most.
    if (array.chunk_bytes() > (uint64_t(64) << 20)) return;
    const std::vector<uint8_t> chunk =
        lamina::detail::decode_zarr_chunk(input.substr(at + kMarker.size()), array, "fuzz.zarr", "0.0.0");
    if (chunk.size() != array.chunk_bytes()) __builtin_trap();
  }, "fuzz.zarr: ");
  return 0;
}
