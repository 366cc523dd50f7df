#include "lamina/serve/token.h"

#include <random>

namespace lamina {

std::string make_token() {
  std::random_device device;  // libstdc++ on Linux: getrandom / /dev/urandom
  static const char kHex[] = "0123456789abcdef";
  std::string token;
  for (int word = 0; word < 4; ++word) {
    const uint32_t bits = device();
    for (int nibble = 0; nibble < 8; ++nibble) token.push_back(kHex[(bits >> (4 * nibble)) & 0xf]);
  }
  return token;
}

bool token_matches(std::string_view given, std::string_view token) {
  if (given.size() != token.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < token.size(); ++i) diff |= static_cast<unsigned char>(given[i] ^ token[i]);
  return diff == 0;
}

}  // namespace lamina
