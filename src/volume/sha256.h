// SHA-256 (FIPS 180-4), used to prove that readers decode voxels bit-exactly.
#pragma once

#include <string>
#include <string_view>

namespace lamina {

// Lower-case hex digest of `bytes`.
std::string sha256_hex(std::string_view bytes);

}  // namespace lamina
