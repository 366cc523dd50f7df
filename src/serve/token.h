// The server's access token: 128 random bits, required on every request.
#pragma once

#include <string>
#include <string_view>

namespace lamina {

// 32 lowercase hex digits from std::random_device (the kernel's random source).
std::string make_token();
// Compares in time independent of where the strings differ.
bool token_matches(std::string_view given, std::string_view token);

}  // namespace lamina
