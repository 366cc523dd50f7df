// libFuzzer target: parse_client_message on arbitrary text, as `lamina serve`
// parses every WebSocket text frame; a parsed view's JSON must parse back to
// the same state, and a refusal must be a one-line bad-input "message: ...".
#include <string_view>

#include "lamina/common/error.h"
#include "lamina/serve/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  lamina::ServeLimits limits;
  limits.volume_count = 3;
  limits.presets = {"default", "ct-bone", "Viridis (matplotlib)"};
  try {
    const lamina::ClientMessage m = lamina::parse_client_message(text, limits);
    if (m.type == lamina::MessageType::view || m.type == lamina::MessageType::slices) {
      const lamina::ViewState again = lamina::parse_view_state(lamina::to_json(m.state), limits);
      if (lamina::to_json(again) != lamina::to_json(m.state)) __builtin_trap();
    }
  } catch (const lamina::Error& e) {
    const std::string_view what = e.what();
    if (e.kind != lamina::ErrorKind::bad_input || !what.starts_with("message: ") ||
        what.find('\n') != std::string_view::npos)
      __builtin_trap();
  }
  return 0;
}
