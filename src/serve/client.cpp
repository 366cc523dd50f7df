#include "lamina/serve/client.h"

#include <civetweb.h>

#include <algorithm>
#include <chrono>

namespace lamina {

namespace {

// Text frames a slow client may have waiting before more are dropped (its
// frames are never queued: one is in flight at most; an unsent histogram,
// slice or error is replaced by the next).
constexpr size_t kMaxOutbox = 64;

}  // namespace

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void Client::send(Outgoing message) {
  {
    const std::lock_guard lock(mutex);
    if (closing) return;
    if (!message.key.empty()) {
      const auto same = std::find_if(outbox.begin(), outbox.end(), [&](const Outgoing& o) { return o.key == message.key; });
      if (same != outbox.end()) {
        *same = std::move(message);
        return;
      }
    }
    if (!message.frame && outbox.size() >= kMaxOutbox) return;
    outbox.push_back(std::move(message));
  }
  wake_writer.notify_one();
}

bool Client::within_rate(double per_second, double now) {
  const std::lock_guard lock(mutex);
  rate_tokens = std::min(per_second, rate_tokens + (now - rate_refilled_ms) * per_second / 1000.0);
  rate_refilled_ms = now;
  if (rate_tokens < 1) return false;
  rate_tokens -= 1;
  return true;
}

void Client::write_loop() {
  for (;;) {
    Outgoing message;
    {
      std::unique_lock lock(mutex);
      wake_writer.wait(lock, [&] { return closing || !outbox.empty(); });
      if (closing) return;
      message = std::move(outbox.front());
      outbox.pop_front();
    }
    const int opcode = message.binary ? MG_WEBSOCKET_OPCODE_BINARY : MG_WEBSOCKET_OPCODE_TEXT;
    // A frame stays in flight until the client acknowledges it.
    if (mg_websocket_write(conn, opcode, message.bytes.data(), message.bytes.size()) <= 0) return;
  }
}

void Client::close() {
  {
    const std::lock_guard lock(mutex);
    closing = true;
  }
  wake_writer.notify_all();
  if (writer.joinable()) writer.join();
}

}  // namespace lamina
