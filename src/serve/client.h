// One WebSocket client of a Server (server.h): its view, interaction budget
// and outgoing messages. Its messages are written by a thread of its own
// (write_loop), so a client that reads slowly delays only itself; its frames
// are never queued (one is in flight at most), and an unsent histogram,
// slice or error is replaced by the next of its kind.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "lamina/interaction/interaction_budget.h"
#include "lamina/serve/protocol.h"
#include "lamina/transfer/transfer_function.h"

struct mg_connection;

namespace lamina {

struct Outgoing {
  std::string bytes;
  bool binary = false;
  bool frame = false;  // a view's frame (never dropped: one is in flight at most)
  std::string key;     // a later message with the same key replaces this one while unsent
};

struct Client {
  mg_connection* conn = nullptr;
  std::mutex mutex;
  std::condition_variable wake_writer;
  std::deque<Outgoing> outbox;
  bool closing = false;
  std::thread writer;

  std::optional<ViewState> state;  // the latest view asked for
  int64_t seq = 0;
  InteractionBudget budget;
  bool in_flight = false;          // a frame is being drawn, sent, or not yet acknowledged
  bool drawn = false;              // a frame of the latest view has been taken to draw
  double held_until_ms = 0;        // the latest view is held (interacting) until then: no refinement before
  int64_t frames = 0;              // frames drawn for this client; the last one's number awaits its ack

  double rate_tokens = 0;          // the message-rate bucket
  double rate_refilled_ms = 0;

  // The render thread's own: the transfer function of the last frame's view.
  std::string tf_key;
  std::optional<TransferFunction> tf;

  explicit Client(const InteractionParams& params) : budget(params) {}

  // Queues `message` for the writer (dropped once closing, or when the
  // outbox is full and it is not a frame; replacing an unsent one of its key).
  void send(Outgoing message);
  void send_text(std::string text, std::string key = {}) { send({std::move(text), false, false, std::move(key)}); }
  // Takes one message of the sustained `per_second` rate (bursts of as many) at now_ms; false: over it.
  bool within_rate(double per_second, double now_ms);
  // The writer thread: sends the outbox until closing or the connection fails.
  void write_loop();
  // Stops the writer and waits for it.
  void close();
};

double now_ms();

}  // namespace lamina
