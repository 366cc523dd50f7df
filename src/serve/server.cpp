// Starting and stopping a Server (server.h): the volume store, the
// renderer, civetweb and the render thread; its parts are in server_impl.h.
#include "lamina/serve/server.h"

#include <civetweb.h>

#include "lamina/common/error.h"
#include "lamina/serve/server_impl.h"
#include "lamina/serve/session_renderer.h"
#include "lamina/serve/token.h"

namespace lamina {

namespace {

int quiet_log(const mg_connection*, const char*) { return 1; }

}  // namespace

void Server::Impl::wake_renderer() {
  {
    const std::lock_guard lock(render_mutex);
    ++generation;
  }
  render_wake.notify_one();
}

std::vector<std::shared_ptr<Client>> Server::Impl::all_clients() {
  const std::lock_guard lock(clients_mutex);
  return clients;
}

Server::Server(const ServeParams& params) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.params = params;
  s.token = make_token();
  VolumeStoreParams volumes = params.volumes;
  if (params.renderer) volumes.coarse_factor = 1;  // a FrameRenderer of its own keeps its own coarse levels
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
  for (const auto& client : s.all_clients()) client->close();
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
