// libFuzzer target: Zarr and OME-Zarr metadata. The input is a .zarray, then
// a .zattrs after a "\n--zattrs--\n" line; each is parsed on its own.
#include "fuzz_limits.h"
#include "lamina/volume/zarr.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input = lamina::fuzz::as_text(data, size);
  constexpr std::string_view kMarker = "\n--zattrs--\n";
  const size_t at = input.find(kMarker);
  const std::string_view zarray = input.substr(0, at);
  const std::string_view zattrs = at == std::string_view::npos ? std::string_view() : input.substr(at + kMarker.size());
  lamina::fuzz::refuse_cleanly([&] { lamina::detail::parse_zarray(zarray, "fuzz.zarray"); }, "fuzz.zarray: ");
  lamina::fuzz::refuse_cleanly([&] { lamina::detail::parse_ome_multiscale(zattrs, "fuzz.zattrs"); }, "fuzz.zattrs: ");
  return 0;
}
