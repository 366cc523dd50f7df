// The WebSocket side of a Server: a client's connection (the token, the
// client limit), its hello, and its messages (protocol.h): views (which
// reset its budget's clock), acks (which let its next frame be drawn),
// slices and histograms (answered at once, on civetweb's thread), and every
// volume's loading state.
#include <civetweb.h>

#include <algorithm>

#include "lamina/common/error.h"
#include "lamina/serve/jpeg.h"
#include "lamina/serve/server_impl.h"
#include "lamina/serve/slices.h"

namespace lamina {

using json = nlohmann::json;

namespace {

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

}  // namespace

void Server::Impl::volume_changed(int index) {
  {
    const std::lock_guard lock(clients_mutex);
    const std::string text = dump_json({{"type", "volume"}, {"volume", info_json(store->info(index))}});
    for (const auto& client : clients) client->send_text(text, "volume " + std::to_string(index));
  }
  wake_renderer();
}

void Server::Impl::hello(Client& client) {
  json volumes = json::array();
  for (int i = 0; i < store->count(); ++i) volumes.push_back(info_json(store->info(i)));
  client.send_text(dump_json({{"type", "hello"},
                              {"volumes", volumes},
                              {"presets", store->presets()},
                              {"modes", renderer->modes()},
                              {"limits",
                               {{"max_message_bytes", limits.max_message_bytes},
                                {"max_image_size", limits.max_image_size},
                                {"messages_per_second", params.messages_per_second},
                                {"budget_ms", params.budget.budget_ms}}}}));
}

void Server::Impl::view_changed(Client& client, const ClientMessage& m) {
  // The budget's coarse rungs are the volume's coarse level, where the renderer draws one (slice3d).
  const std::shared_ptr<const Volume> volume = store->volume(m.state.volume);
  const int coarse = !volume || m.state.mode != "slice3d" ? 1 : renderer->coarse_factor(m.state.volume, *volume);
  {
    const std::lock_guard lock(client.mutex);
    client.state = m.state;
    client.seq = m.seq;
    if (client.budget.params().coarse_factor != coarse) {
      InteractionParams budget = params.budget;
      budget.coarse_factor = coarse;
      client.budget = InteractionBudget(budget);
    }
    const double now = now_ms();
    client.budget.changed(now, double(m.state.camera.width) * double(m.state.camera.height));
    client.drawn = false;
    client.held_until_ms = m.interacting ? now + params.held_rest_ms : 0;
  }
  wake_renderer();
}

void Server::Impl::send_slices(Client& client, const ClientMessage& m) {
  const std::shared_ptr<const Volume> volume = store->volume(m.state.volume);
  const std::shared_ptr<const Histogram> histogram = store->histogram(m.state.volume);
  if (!volume || !histogram) throw Error(ErrorKind::bad_input, "volume: still loading");
  for (int axis = 2; axis >= 0; --axis) {
    const SliceImage s = extract_slice(*volume, axis, m.state.crosshair, histogram->range);
    const json header = {{"type", "slice"},   {"seq", m.seq},           {"axis", s.axis},
                         {"index", s.index},  {"width", s.width},       {"height", s.height},
                         {"extent", {s.extent_x, s.extent_y}}, {"volume", m.state.volume}};
    client.send({binary_message(dump_json(header), encode_jpeg(s.pixels, s.width, s.height, 1, {.quality = 92})), true,
                 false, "slice " + std::to_string(axis)});
  }
}

void Server::Impl::send_histogram(Client& client, const ClientMessage& m) {
  const std::shared_ptr<const Volume> volume = store->volume(m.state.volume);
  const std::shared_ptr<const Histogram> histogram = store->histogram(m.state.volume);
  if (!volume || !histogram) throw Error(ErrorKind::bad_input, "volume: still loading");
  const TransferFunction tf = store->transfer_function(m.state.preset, {}, *volume);
  // ParaView's preset JSON is a list of one preset.
  json preset = json::parse(to_json(tf));
  if (preset.is_array() && preset.size() == 1) preset = preset[0];
  client.send_text(dump_json({{"type", "histogram"},
                              {"seq", m.seq},
                              {"volume", m.state.volume},
                              {"preset", m.state.preset},
                              {"range", {histogram->range.min, histogram->range.max}},
                              {"counts", histogram->counts},
                              {"tf", preset}}),
                   "histogram");
}

void Server::Impl::receive(Client& client, int opcode, bool fin, std::string_view data) {
  if (!client.within_rate(params.messages_per_second, now_ms())) {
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
      case MessageType::view: view_changed(client, m); break;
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

int ws_connect(const mg_connection* conn, void* data) {
  Server::Impl& s = *static_cast<Server::Impl*>(data);
  if (!s.authorized(mg_get_request_info(conn))) return 1;
  const std::lock_guard lock(s.clients_mutex);
  return int(s.clients.size()) >= s.params.max_clients ? 1 : 0;
}

void ws_ready(mg_connection* conn, void* data) {
  Server::Impl& s = *static_cast<Server::Impl*>(data);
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
  client->writer = std::thread([client] { client->write_loop(); });
}

int ws_data(mg_connection* conn, int bits, char* data, size_t size, void* cbdata) {
  Server::Impl& s = *static_cast<Server::Impl*>(cbdata);
  auto* client = static_cast<Client*>(mg_get_user_connection_data(conn));
  const int opcode = bits & 0xf;
  if (opcode == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE) return 0;
  if (opcode == MG_WEBSOCKET_OPCODE_PING || opcode == MG_WEBSOCKET_OPCODE_PONG || !client) return 1;
  s.receive(*client, opcode, (bits & 0x80) != 0, std::string_view(data, size));
  return 1;
}

void ws_close(const mg_connection* conn, void* data) {
  Server::Impl& s = *static_cast<Server::Impl*>(data);
  auto* raw = static_cast<Client*>(mg_get_user_connection_data(conn));
  std::shared_ptr<Client> client;
  {
    const std::lock_guard lock(s.clients_mutex);
    const auto it = std::find_if(s.clients.begin(), s.clients.end(), [&](const auto& c) { return c.get() == raw; });
    if (it == s.clients.end()) return;
    client = *it;
    s.clients.erase(it);
  }
  client->close();
}

}  // namespace lamina
