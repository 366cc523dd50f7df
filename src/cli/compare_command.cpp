// lamina compare A B: SPEC 5 metrics between two images, one JSON line.
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "lamina/cli/commands.h"
#include "lamina/image/image.h"

namespace lamina::cli {

int compare_command(const std::vector<std::string>& args) {
  std::string a, b;
  FlagParser parser("lamina compare");
  parser.positional("A", &a, true, "test image (.pfm or .png)");
  parser.positional("B", &b, true, "reference image (.pfm or .png)");
  if (!parser.parse(args)) return 0;
  const Image test = read_image(a);
  const Image reference = read_image(b);
  // PFM and PNG files hold the composited picture without alpha: compare RGB.
  const ErrorMetrics m = compare_images(test, reference, {.include_alpha = false});
  nlohmann::json out = {{"a", a},          {"b", b},           {"width", test.width}, {"height", test.height},
                        {"channels", "rgb"}, {"rmse", m.rmse}, {"max_abs", m.max_abs}, {"p99", m.p99},
                        {"psnr", std::isfinite(m.psnr) ? nlohmann::json(m.psnr) : nlohmann::json("inf")}};
  std::cout << out.dump() << "\n";
  return 0;
}

}  // namespace lamina::cli
