// The inside of a Server (server.h), shared by its parts, one concept each:
//   client.h           a WebSocket client: its view, budget, outbox and writer
//   session_renderer.h the default FrameRenderer (a RenderSession and the coarse level)
//   frame_schedule.cpp the render thread: whose frame is next, drawing it, the PNG downloads
//   messages.cpp       the WebSocket protocol: hello, views, acks, slices, histograms, volume states
//   http.cpp           HTTP: the token, the page, the PNG download
//   server.cpp         starting and stopping civetweb and the threads
#pragma once

#include <condition_variable>
#include <deque>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "lamina/serve/client.h"
#include "lamina/serve/server.h"

struct mg_connection;
struct mg_context;
struct mg_request_info;

namespace lamina {

// JSON text for a client (invalid UTF-8 in a name replaced, never thrown).
inline std::string dump_json(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

// A PNG download waiting for the render thread.
struct PngJob {
  ViewState state;
  std::promise<std::string> png;
};

struct Server::Impl {
  ServeParams params;
  std::string token;
  ServeLimits limits;
  std::unique_ptr<VolumeStore> store;
  std::shared_ptr<FrameRenderer> renderer;
  mg_context* ctx = nullptr;
  int port = 0;

  std::mutex clients_mutex;
  std::vector<std::shared_ptr<Client>> clients;

  std::mutex render_mutex;
  std::condition_variable render_wake;
  uint64_t generation = 0;  // bumped by everything that may give the render thread work
  bool stopping = false;
  std::deque<std::shared_ptr<PngJob>> png_jobs;
  std::thread render_thread;

  void wake_renderer();
  std::vector<std::shared_ptr<Client>> all_clients();

  // --- frame_schedule.cpp: the render thread.
  struct Work {
    std::shared_ptr<Client> client;
    ViewState state;
    int64_t seq = 0;
    FrameQuality quality;
    std::shared_ptr<const Volume> volume;
  };
  // The transfer function of `state` on `volume`, kept by the client until its view's changes.
  const TransferFunction& transfer_function(Client& client, const ViewState& state, const Volume& volume);
  // The client's next frame, if one is due; else lowers wake_at to when its refinement is.
  std::optional<Work> take_work(const std::shared_ptr<Client>& client, double now, double& wake_at);
  void draw(Work& work);
  void draw_png(PngJob& job);
  // Queues a PNG download for the render thread.
  std::future<std::string> request_png(const ViewState& state);
  void render_loop();

  // --- messages.cpp: the WebSocket protocol.
  // Every client hears a volume's new state (under clients_mutex, as hello is sent, so hello always comes first).
  void volume_changed(int index);
  void hello(Client& client);
  void receive(Client& client, int opcode, bool fin, std::string_view data);
  void view_changed(Client& client, const ClientMessage& m);
  void send_slices(Client& client, const ClientMessage& m);
  void send_histogram(Client& client, const ClientMessage& m);

  // --- http.cpp.
  bool authorized(const mg_request_info* request) const;
};

// civetweb's handlers (their `data` is the Server::Impl).
int http_handler(mg_connection* conn, void* data);                              // http.cpp
int ws_connect(const mg_connection* conn, void* data);                          // messages.cpp
void ws_ready(mg_connection* conn, void* data);
int ws_data(mg_connection* conn, int bits, char* data, size_t size, void* cbdata);
void ws_close(const mg_connection* conn, void* data);

}  // namespace lamina
