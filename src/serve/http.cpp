// The HTTP side of a Server: every request needs the token (token.h); the
// page's files come from the binary (page.h) with the token filled into
// their links, and /png draws the view a query names at full quality on the
// render thread.
#include <civetweb.h>

#include <chrono>
#include <cstring>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/serve/page.h"
#include "lamina/serve/server_impl.h"
#include "lamina/serve/token.h"

namespace lamina {

namespace {

// How long an HTTP PNG download may wait for the render thread (ms).
constexpr int kPngWaitMs = 10 * 60 * 1000;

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

// GET /png?token=T&state=VIEW: the view at full quality, as a PNG.
int png_download(Server::Impl& s, mg_connection* conn, const mg_request_info* request) {
  std::vector<char> text(size_t(s.limits.max_message_bytes) + 1);
  const int n = mg_get_var(request->query_string, std::strlen(request->query_string), "state", text.data(), text.size());
  if (n == -2) {
    respond(conn, 413, "text/plain", "message: too large\n");
    return 413;
  }
  try {
    const ViewState state = parse_view_state(n > 0 ? std::string_view(text.data(), size_t(n)) : "{}", s.limits);
    std::future<std::string> png = s.request_png(state);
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

// The page's file `name`, its own links carrying the token: page/index.html
// writes `__TOKEN__` where each link's token goes, and every one is replaced.
std::string page_with_token(std::string_view file, const std::string& token) {
  constexpr std::string_view kTokenMarker = "__TOKEN__";
  std::string body;
  for (std::string_view rest = file;;) {
    const size_t at = rest.find(kTokenMarker);
    body.append(rest.substr(0, at));
    if (at == std::string_view::npos) break;
    body.append(token);
    rest.remove_prefix(at + kTokenMarker.size());
  }
  return body;
}

}  // namespace

bool Server::Impl::authorized(const mg_request_info* request) const {
  const char* query = request->query_string;
  if (!query) return false;
  char given[128];
  const int n = mg_get_var(query, std::strlen(query), "token", given, sizeof given);
  return n > 0 && token_matches(std::string_view(given, size_t(n)), token);
}

int http_handler(mg_connection* conn, void* data) {
  Server::Impl& s = *static_cast<Server::Impl*>(data);
  const mg_request_info* request = mg_get_request_info(conn);
  if (!s.authorized(request)) {
    respond(conn, 403, "text/plain", "lamina serve: this address needs the token printed when the server started\n");
    return 403;
  }
  const std::string uri = request->local_uri ? request->local_uri : "";
  if (uri == "/png") return png_download(s, conn, request);
  const std::string name = uri == "/" ? "index.html" : uri.substr(1);
  const std::optional<std::string_view> file = page_file(name);
  if (!file || uri.find('/', 1) != std::string::npos) {
    respond(conn, 404, "text/plain", "lamina serve: no such page\n");
    return 404;
  }
  respond(conn, 200, content_type(name), page_with_token(*file, s.token));
  return 200;
}

}  // namespace lamina
