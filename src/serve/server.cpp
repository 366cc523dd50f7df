#include "lamina/serve/server.h"

#include <civetweb.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <future>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/image/image.h"
#include "lamina/render/coarse_render.h"
#include "lamina/render/frame_quality.h"
#include "lamina/render/render_session.h"
#include "lamina/serve/jpeg.h"
#include "lamina/serve/page.h"
#include "lamina/serve/protocol.h"
#include "lamina/serve/slices.h"
#include "lamina/serve/token.h"
#include "lamina/serve/view_frame.h"

namespace lamina {

namespace {

using json = nlohmann::json;

// Text frames a slow client may have waiting before more are dropped (its
// frames are never queued: one is in flight at most; an unsent histogram,
// slice or error is replaced by the next).
constexpr size_t kMaxOutbox = 64;
// How long an HTTP PNG download may wait for the render thread (ms).
constexpr int kPngWaitMs = 10 * 60 * 1000;

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

json info_json(const VolumeInfo& v) {
  return {{"index", v.index},
          {"name", v.name},
          {"loaded", v.loaded},
          {"error", v.error},
          {"phase", v.phase},
          {"fraction", v.fraction},
          {"dims", {v.dims.x, v.dims.y, v.dims.z}},
          {"spacing", {v.spacing.x, v.spacing.y, v.spacing.z}},
          {"range", {v.range.min, v.range.max}}};
}

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

struct Outgoing {
  std::string bytes;
  bool binary = false;
  bool frame = false;  // a view's frame (never dropped: one is in flight at most)
  std::string key;     // a later message with the same key replaces this one while unsent
};

// One WebSocket client: its view, budget and outgoing messages.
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
  int64_t frames = 0;              // frames drawn for this client; the last one's number awaits its ack

  double rate_tokens = 0;          // the message-rate bucket
  double rate_refilled_ms = 0;

  // The render thread's own: the transfer function of the last frame's view.
  std::string tf_key;
  std::optional<TransferFunction> tf;

  explicit Client(const InteractionParams& params) : budget(params) {}

  void send(Outgoing message) {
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
  void send_text(std::string text, std::string key = {}) { send({std::move(text), false, false, std::move(key)}); }
};

// The default FrameRenderer: one RenderSession, and the volume's coarse
// level for the budget's coarse rungs (render/coarse_render.h: the same
// camera, transfer function and sampling rule, so it looks like a blurred
// copy of the full image).
class SessionRenderer final : public FrameRenderer {
 public:
  SessionRenderer(std::optional<Backend> backend, int texture_budget_mb, const VolumeStore& store)
      : session_(backend), texture_budget_mb_(texture_budget_mb), store_(store) {}

  Frame render(const ViewState& state, const FrameQuality& quality, const std::shared_ptr<const Volume>& volume,
               const TransferFunction& tf) override {
    FrameParams params = view_frame_params(state, *volume, quality);
    params.render.texture_budget_mb = texture_budget_mb_;
    if (quality.coarse && params.mode == RenderMode::slice3d && !tf.categorical)
      if (const std::shared_ptr<const Volume> coarse = store_.coarse(state.volume))
        return session_.render(coarse, coarse_transfer_function(tf, *volume), params);
    return session_.render(volume, tf, params);
  }

 private:
  RenderSession session_;
  int texture_budget_mb_ = 0;
  const VolumeStore& store_;
};

struct PngJob {
  ViewState state;
  std::promise<std::string> png;
};

}  // namespace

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

  void wake_renderer() {
    {
      const std::lock_guard lock(render_mutex);
      ++generation;
    }
    render_wake.notify_one();
  }

  std::vector<std::shared_ptr<Client>> all_clients() {
    const std::lock_guard lock(clients_mutex);
    return clients;
  }

  // The state is read and sent under clients_mutex, as a new client's hello
  // is, so every client hears the volume's states in order, after its hello.
  void volume_changed(int index) {
    {
      const std::lock_guard lock(clients_mutex);
      const std::string text = dump({{"type", "volume"}, {"volume", info_json(store->info(index))}});
      for (const auto& client : clients) client->send_text(text, "volume " + std::to_string(index));
    }
    wake_renderer();
  }

  // --- Step 1: what a view asks the renderer for (view_frame.h), and its transfer function.
  const TransferFunction& transfer_function(Client& client, const ViewState& state, const Volume& volume) {
    json opacity = json::array();
    for (const OpacityPoint& o : state.opacity) opacity.push_back({o.x, o.alpha});
    const std::string key = dump({state.volume, state.preset, opacity});  // exact: JSON keeps every double's digits
    if (!client.tf || key != client.tf_key) {
      client.tf.reset();
      client.tf = store->transfer_function(state.preset, state.opacity, volume);
      client.tf_key = key;
    }
    return *client.tf;
  }

  // --- Step 2: the render thread.
  struct Work {
    std::shared_ptr<Client> client;
    ViewState state;
    int64_t seq = 0;
    FrameQuality quality;
    std::shared_ptr<const Volume> volume;
  };

  // The client's next frame, if one is due; else when its refinement is.
  std::optional<Work> take_work(const std::shared_ptr<Client>& client, double now, double& wake_at) {
    const std::lock_guard lock(client->mutex);
    if (client->closing || client->in_flight || !client->state) return std::nullopt;
    std::shared_ptr<const Volume> volume = store->volume(client->state->volume);
    if (!volume) return std::nullopt;
    const std::optional<FrameQuality> quality = client->budget.next_frame(now);
    if (!quality) {
      if (!client->budget.final_shown()) wake_at = std::min(wake_at, client->budget.refine_at_ms());
      return std::nullopt;
    }
    client->in_flight = true;
    return Work{client, *client->state, client->seq, *quality, std::move(volume)};
  }

  void draw(Work& w) {
    Client& client = *w.client;
    try {
      const auto start = std::chrono::steady_clock::now();
      const TransferFunction& tf = transfer_function(client, w.state, *w.volume);
      const Frame frame = renderer->render(w.state, w.quality, w.volume, tf);
      const bool full = w.quality.full();
      JpegParams jpeg;
      jpeg.quality = full ? params.final_jpeg_quality : params.moving_jpeg_quality;
      jpeg.subsample = !full;
      const std::string bytes = encode_jpeg(displayed_rgb8(frame.image, glm::vec3(w.state.background)),
                                            frame.image.width, frame.image.height, 3, jpeg);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      const json header = {{"type", "frame"},
                           {"seq", w.seq},
                           {"width", frame.image.width},
                           {"height", frame.image.height},
                           {"view_width", w.state.camera.width},
                           {"view_height", w.state.camera.height},
                           {"image_divisor", w.quality.image_divisor},
                           {"sample_factor", w.quality.sample_factor},
                           {"final", full},
                           {"coarse", w.quality.coarse},
                           {"texture_bytes", frame.stats.texture_bytes},
                           {"page_runs", frame.stats.page_runs},
                           {"jpeg_quality", jpeg.quality},
                           {"ms", ms},
                           {"render_ms", frame.frame_ms.median}};
      int64_t number = 0;
      {
        const std::lock_guard lock(client.mutex);
        client.budget.frame_done(w.quality, ms);
        number = ++client.frames;
      }
      json numbered = header;
      numbered["frame"] = number;
      client.send({binary_message(dump(numbered), bytes), true, true, {}});
    } catch (const Error& e) {
      {
        const std::lock_guard lock(client.mutex);
        client.in_flight = false;
      }
      client.send_text(error_message(e.what(), w.seq));
    }
  }

  void draw_png(PngJob& job) {
    try {
      const std::shared_ptr<const Volume> volume = store->volume(job.state.volume);
      if (!volume) throw Error(ErrorKind::bad_input, "volume: still loading");
      const TransferFunction tf = store->transfer_function(job.state.preset, job.state.opacity, *volume);
      const Frame frame = renderer->render(job.state, FrameQuality{}, volume, tf);
      job.png.set_value(encode_png(frame.image, glm::vec3(job.state.background)));
    } catch (...) {
      job.png.set_exception(std::current_exception());
    }
  }

  void render_loop() {
    size_t next = 0;
    for (;;) {
      uint64_t seen = 0;
      std::shared_ptr<PngJob> png;
      {
        const std::lock_guard lock(render_mutex);
        if (stopping) return;
        seen = generation;
        if (!png_jobs.empty()) {
          png = png_jobs.front();
          png_jobs.pop_front();
        }
      }
      if (png) {
        draw_png(*png);
        continue;
      }
      // The clients in turn, from the one after the last drawn, so none waits behind another.
      const std::vector<std::shared_ptr<Client>> snapshot = all_clients();
      double wake_at = std::numeric_limits<double>::infinity();
      const double now = now_ms();
      std::optional<Work> work;
      for (size_t i = 0; i < snapshot.size() && !work; ++i) {
        const size_t k = (next + i) % snapshot.size();
        work = take_work(snapshot[k], now, wake_at);
        if (work) next = k + 1;
      }
      if (work) {
        draw(*work);
        continue;
      }
      std::unique_lock lock(render_mutex);
      const double wait = std::clamp(wake_at - now_ms(), 1.0, 1000.0);
      render_wake.wait_for(lock, std::chrono::duration<double, std::milli>(wait),
                           [&] { return stopping || generation != seen; });
    }
  }

  // --- Step 3: a client's messages.
  bool within_rate(Client& client) {
    const double now = now_ms();
    const double rate = params.messages_per_second;
    const std::lock_guard lock(client.mutex);
    client.rate_tokens = std::min(rate, client.rate_tokens + (now - client.rate_refilled_ms) * rate / 1000.0);
    client.rate_refilled_ms = now;
    if (client.rate_tokens < 1) return false;
    client.rate_tokens -= 1;
    return true;
  }

  void send_slices(Client& client, const ClientMessage& m) {
    const std::shared_ptr<const Volume> volume = store->volume(m.state.volume);
    const std::shared_ptr<const Histogram> histogram = store->histogram(m.state.volume);
    if (!volume || !histogram) throw Error(ErrorKind::bad_input, "volume: still loading");
    for (int axis = 2; axis >= 0; --axis) {
      const SliceImage s = extract_slice(*volume, axis, m.state.crosshair, histogram->range);
      const json header = {{"type", "slice"},   {"seq", m.seq},           {"axis", s.axis},
                           {"index", s.index},  {"width", s.width},       {"height", s.height},
                           {"extent", {s.extent_x, s.extent_y}}, {"volume", m.state.volume}};
      client.send({binary_message(dump(header), encode_jpeg(s.pixels, s.width, s.height, 1, {.quality = 92})), true,
                   false, "slice " + std::to_string(axis)});
    }
  }

  void send_histogram(Client& client, const ClientMessage& m) {
    const std::shared_ptr<const Volume> volume = store->volume(m.state.volume);
    const std::shared_ptr<const Histogram> histogram = store->histogram(m.state.volume);
    if (!volume || !histogram) throw Error(ErrorKind::bad_input, "volume: still loading");
    const TransferFunction tf = store->transfer_function(m.state.preset, {}, *volume);
    // ParaView's preset JSON is a list of one preset.
    json preset = json::parse(to_json(tf));
    if (preset.is_array() && preset.size() == 1) preset = preset[0];
    client.send_text(dump({{"type", "histogram"},
                           {"seq", m.seq},
                           {"volume", m.state.volume},
                           {"preset", m.state.preset},
                           {"range", {histogram->range.min, histogram->range.max}},
                           {"counts", histogram->counts},
                           {"tf", preset}}),
                     "histogram");
  }

  void receive(Client& client, int opcode, bool fin, std::string_view data) {
    if (!within_rate(client)) {
      client.send_text(error_message("message: over the rate limit of " +
                                         std::to_string(int(params.messages_per_second)) + " a second",
                                     0),
                       "error");
      return;
    }
    if (opcode != MG_WEBSOCKET_OPCODE_TEXT || !fin) {
      client.send_text(error_message("message: expected one unfragmented text frame of JSON", 0), "error");
      return;
    }
    int64_t seq = 0;
    try {
      const ClientMessage m = parse_client_message(data, limits);
      seq = m.seq;
      switch (m.type) {
        case MessageType::view: {
          {
            const std::lock_guard lock(client.mutex);
            client.state = m.state;
            client.seq = m.seq;
            // The budget's coarse rungs are the volume's coarse level, where the renderer draws one (slice3d).
            const int coarse =
                params.renderer || m.state.mode != "slice3d" ? 1 : store->coarse_factor(m.state.volume);
            if (client.budget.params().coarse_factor != coarse) {
              InteractionParams budget = params.budget;
              budget.coarse_factor = coarse;
              client.budget = InteractionBudget(budget);
            }
            client.budget.changed(now_ms(), double(m.state.camera.width) * double(m.state.camera.height));
          }
          wake_renderer();
          break;
        }
        case MessageType::slices: send_slices(client, m); break;
        case MessageType::histogram: send_histogram(client, m); break;
        case MessageType::ack: {
          bool ended = false;
          {
            const std::lock_guard lock(client.mutex);
            ended = client.in_flight && m.frame == client.frames;
            if (ended) client.in_flight = false;
          }
          if (ended) wake_renderer();
          break;
        }
      }
    } catch (const Error& e) {
      client.send_text(error_message(e.what(), seq), "error");
    }
  }

  void write_loop(Client& client) {
    for (;;) {
      Outgoing message;
      {
        std::unique_lock lock(client.mutex);
        client.wake_writer.wait(lock, [&] { return client.closing || !client.outbox.empty(); });
        if (client.closing) return;
        message = std::move(client.outbox.front());
        client.outbox.pop_front();
      }
      const int opcode = message.binary ? MG_WEBSOCKET_OPCODE_BINARY : MG_WEBSOCKET_OPCODE_TEXT;
      // A frame stays in flight until the client acknowledges it.
      if (mg_websocket_write(client.conn, opcode, message.bytes.data(), message.bytes.size()) <= 0) return;
    }
  }

  void hello(Client& client) {
    json volumes = json::array();
    for (int i = 0; i < store->count(); ++i) volumes.push_back(info_json(store->info(i)));
    client.send_text(dump({{"type", "hello"},
                           {"volumes", volumes},
                           {"presets", store->presets()},
                           {"modes", renderer->modes()},
                           {"limits",
                            {{"max_message_bytes", limits.max_message_bytes},
                             {"max_image_size", limits.max_image_size},
                             {"messages_per_second", params.messages_per_second},
                             {"budget_ms", params.budget.budget_ms}}}}));
  }

  bool authorized(const mg_request_info* request) const {
    const char* query = request->query_string;
    if (!query) return false;
    char given[128];
    const int n = mg_get_var(query, std::strlen(query), "token", given, sizeof given);
    return n > 0 && token_matches(std::string_view(given, size_t(n)), token);
  }
};

namespace {

using Impl = Server::Impl;

void respond(mg_connection* conn, int status, std::string_view type, std::string_view body,
             const std::string& extra_headers = {}) {
  const char* reason = status == 200 ? "OK" : status == 403 ? "Forbidden" : status == 404 ? "Not Found"
                       : status == 413 ? "Payload Too Large" : status == 503 ? "Service Unavailable" : "Bad Request";
  mg_printf(conn,
            "HTTP/1.1 %d %s\r\nContent-Type: %.*s\r\nContent-Length: %zu\r\nCache-Control: no-store\r\n"
            "X-Content-Type-Options: nosniff\r\nReferrer-Policy: no-referrer\r\n"
            "Content-Security-Policy: default-src 'self'; img-src 'self' blob: data:; connect-src 'self'\r\n"
            "%s\r\n",
            status, reason, int(type.size()), type.data(), body.size(), extra_headers.c_str());
  mg_write(conn, body.data(), body.size());
}

int http_handler(mg_connection* conn, void* data) {
  Impl& s = *static_cast<Impl*>(data);
  const mg_request_info* request = mg_get_request_info(conn);
  if (!s.authorized(request)) {
    respond(conn, 403, "text/plain", "lamina serve: this address needs the token printed when the server started\n");
    return 403;
  }
  const std::string uri = request->local_uri ? request->local_uri : "";
  if (uri == "/png") {
    std::vector<char> text(size_t(s.limits.max_message_bytes) + 1);
    const int n = mg_get_var(request->query_string, std::strlen(request->query_string), "state", text.data(), text.size());
    if (n == -2) {
      respond(conn, 413, "text/plain", "message: too large\n");
      return 413;
    }
    try {
      auto job = std::make_shared<PngJob>();
      job->state = parse_view_state(n > 0 ? std::string_view(text.data(), size_t(n)) : "{}", s.limits);
      std::future<std::string> png = job->png.get_future();
      {
        const std::lock_guard lock(s.render_mutex);
        s.png_jobs.push_back(job);
        ++s.generation;
      }
      s.render_wake.notify_one();
      if (png.wait_for(std::chrono::milliseconds(kPngWaitMs)) != std::future_status::ready) {
        respond(conn, 503, "text/plain", "lamina serve: the renderer is busy\n");
        return 503;
      }
      respond(conn, 200, "image/png", png.get(), "Content-Disposition: attachment; filename=\"lamina.png\"\r\n");
      return 200;
    } catch (const Error& e) {
      respond(conn, 400, "text/plain", std::string(e.what()) + "\n");
      return 400;
    }
  }
  const std::string name = uri == "/" ? "index.html" : uri.substr(1);
  const std::optional<std::string_view> file = page_file(name);
  if (!file || uri.find('/', 1) != std::string::npos) {
    respond(conn, 404, "text/plain", "lamina serve: no such page\n");
    return 404;
  }
  // The page's own links carry the token.
  constexpr std::string_view kPlaceholder = "__TOKEN__";
  std::string body;
  for (std::string_view rest = *file;;) {
    const size_t at = rest.find(kPlaceholder);
    body.append(rest.substr(0, at));
    if (at == std::string_view::npos) break;
    body.append(s.token);
    rest.remove_prefix(at + kPlaceholder.size());
  }
  respond(conn, 200, content_type(name), body);
  return 200;
}

int ws_connect(const mg_connection* conn, void* data) {
  Impl& s = *static_cast<Impl*>(data);
  if (!s.authorized(mg_get_request_info(conn))) return 1;
  const std::lock_guard lock(s.clients_mutex);
  return int(s.clients.size()) >= s.params.max_clients ? 1 : 0;
}

void ws_ready(mg_connection* conn, void* data) {
  Impl& s = *static_cast<Impl*>(data);
  auto client = std::make_shared<Client>(s.params.budget);
  client->conn = conn;
  client->rate_tokens = s.params.messages_per_second;
  client->rate_refilled_ms = now_ms();
  mg_set_user_connection_data(conn, client.get());
  {
    const std::lock_guard lock(s.clients_mutex);
    s.hello(*client);
    s.clients.push_back(client);
  }
  client->writer = std::thread([&s, client] { s.write_loop(*client); });
}

int ws_data(mg_connection* conn, int bits, char* data, size_t size, void* cbdata) {
  Impl& s = *static_cast<Impl*>(cbdata);
  auto* client = static_cast<Client*>(mg_get_user_connection_data(conn));
  const int opcode = bits & 0xf;
  if (opcode == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE) return 0;
  if (opcode == MG_WEBSOCKET_OPCODE_PING || opcode == MG_WEBSOCKET_OPCODE_PONG || !client) return 1;
  s.receive(*client, opcode, (bits & 0x80) != 0, std::string_view(data, size));
  return 1;
}

void ws_close(const mg_connection* conn, void* data) {
  Impl& s = *static_cast<Impl*>(data);
  auto* raw = static_cast<Client*>(mg_get_user_connection_data(conn));
  std::shared_ptr<Client> client;
  {
    const std::lock_guard lock(s.clients_mutex);
    const auto it = std::find_if(s.clients.begin(), s.clients.end(), [&](const auto& c) { return c.get() == raw; });
    if (it == s.clients.end()) return;
    client = *it;
    s.clients.erase(it);
  }
  {
    const std::lock_guard lock(client->mutex);
    client->closing = true;
  }
  client->wake_writer.notify_all();
  if (client->writer.joinable()) client->writer.join();
}

int quiet_log(const mg_connection*, const char*) { return 1; }

}  // namespace

Server::Server(const ServeParams& params) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.params = params;
  s.token = make_token();
  VolumeStoreParams volumes = params.volumes;
  if (params.renderer) volumes.coarse_factor = 1;  // a FrameRenderer of its own draws no coarse level
  s.store = std::make_unique<VolumeStore>(volumes, [&s](int index) { s.volume_changed(index); });
  s.renderer = params.renderer ? params.renderer
                               : std::make_shared<SessionRenderer>(params.backend, params.texture_budget_mb, *s.store);
  s.limits.max_message_bytes = params.max_message_bytes;
  s.limits.max_image_size = params.max_image_size;
  s.limits.volume_count = s.store->count();
  s.limits.presets = s.store->presets();

  if (!mg_check_feature(MG_FEATURES_WEBSOCKET)) throw Error(ErrorKind::usage, "lamina serve: civetweb was built without WebSocket");
  mg_init_library(0);
  // An IPv6 address is written in brackets.
  std::string address = params.bind;
  if (address.find(':') != std::string::npos) address = std::string("[").append(params.bind).append("]");
  const std::string ports = address + ":" + std::to_string(params.port);
  const std::string threads = std::to_string(params.max_clients + 8);
  const char* options[] = {"listening_ports", ports.c_str(), "num_threads", threads.c_str(), "request_timeout_ms",
                           "60000", "enable_keep_alive", "yes", nullptr};
  mg_callbacks callbacks{};
  callbacks.log_message = quiet_log;
  s.ctx = mg_start(&callbacks, &s, options);
  if (!s.ctx) {
    mg_exit_library();
    throw Error(ErrorKind::usage, "--bind/--port: cannot listen on " + ports);
  }
  mg_set_request_handler(s.ctx, "/", http_handler, &s);
  mg_set_websocket_handler(s.ctx, "/ws", ws_connect, ws_ready, ws_data, ws_close, &s);
  mg_server_port listening[4];
  const int n = mg_get_server_ports(s.ctx, 4, listening);
  s.port = n > 0 ? listening[0].port : params.port;

  s.render_thread = std::thread([&s] { s.render_loop(); });
  s.store->start();
}

Server::~Server() {
  Impl& s = *impl_;
  mg_stop(s.ctx);
  for (const auto& client : s.all_clients()) {
    {
      const std::lock_guard lock(client->mutex);
      client->closing = true;
    }
    client->wake_writer.notify_all();
    if (client->writer.joinable()) client->writer.join();
  }
  {
    const std::lock_guard lock(s.render_mutex);
    s.stopping = true;
  }
  s.render_wake.notify_all();
  s.render_thread.join();
  for (const auto& job : s.png_jobs) job->png.set_exception(std::make_exception_ptr(Error(ErrorKind::usage, "stopped")));
  s.store.reset();
  mg_exit_library();
}

int Server::port() const { return impl_->port; }
const std::string& Server::token() const { return impl_->token; }

std::string Server::url() const {
  const std::string& bind = impl_->params.bind;
  std::string host = bind == "0.0.0.0" ? "127.0.0.1" : bind == "::" ? "[::1]" : bind;
  if (host.find(':') != std::string::npos && host.front() != '[') host = std::string("[").append(host).append("]");
  return "http://" + host + ":" + std::to_string(impl_->port) + "/?token=" + impl_->token;
}

}  // namespace lamina
