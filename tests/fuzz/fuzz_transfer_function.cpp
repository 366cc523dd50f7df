// libFuzzer target: parse_transfer_function on arbitrary text; a parsed
// function is evaluated across and beyond its range.
#include <cmath>
#include <string_view>

#include "lamina/common/error.h"
#include "lamina/transfer/transfer_function.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view json(reinterpret_cast<const char*>(data), size);
  try {
    const lamina::TransferFunction tf = lamina::parse_transfer_function(json, "fuzz.json");
    const lamina::ValueRange range = lamina::defined_range(tf);
    for (int i = -2; i <= 12; ++i) {
      const double x = range.min + (range.max - range.min) * i / 10.0;
      const double a = lamina::opacity_at(tf, x);
      if (!tf.opacities.empty() && std::isfinite(x) && !(a >= 0 && a <= 1)) __builtin_trap();
      lamina::color_at(tf, x);
    }
    lamina::parse_transfer_function(lamina::to_json(tf), "fuzz.json");
  } catch (const lamina::Error& e) {
    const std::string_view m = e.what();
    if (e.kind != lamina::ErrorKind::bad_input || !m.starts_with("fuzz.json: ") || m.find('\n') != std::string_view::npos)
      __builtin_trap();
  }
  return 0;
}
