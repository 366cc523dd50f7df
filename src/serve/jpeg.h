// JPEG encoding through libturbojpeg.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lamina {

struct JpegParams {
  int quality = 90;       // 1..100
  bool subsample = true;  // 4:2:0 chroma (smaller, for moving views); false: 4:4:4
};

// Encodes 8-bit pixels, rows from the top: `channels` 3 (RGB) or 1 (grey).
// Throws a lamina::Error if turbojpeg fails.
std::string encode_jpeg(const std::vector<uint8_t>& pixels, int width, int height, int channels,
                        const JpegParams& params);

}  // namespace lamina
