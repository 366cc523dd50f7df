// `lamina serve`: the browser as the client of a renderer on this machine.
//
//   ServeParams params;
//   params.volumes.paths = {"head.nrrd"};
//   Server server(params);                 // listening, loading, rendering
//   std::cout << server.url() << "\n";     // http://127.0.0.1:PORT/?token=...
//   ...                                    // ~Server stops everything
//
// HTTP and WebSocket come from civetweb. Every request, the page's files
// and the WebSocket included, needs the token the URL carries. Each client
// has its own view (protocol.h) and interaction budget; one render thread
// holds the GL context (a RenderSession) and takes the clients in turn,
// drawing a client's latest view only when the client has acknowledged its
// previous frame (at most one frame in flight per client: the latest view
// wins, nothing queues). Each client's messages are sent by a thread of its
// own, so a client that reads slowly delays only itself.
//
// What draws a frame is a FrameRenderer: by default a RenderSession on the
// render thread (with the volume's coarse level for the budget's coarse
// rungs); `lamina-mpi serve` gives one that draws each frame across its
// ranks, each with its part of the coarse level, and composites them with
// IceT (distributed/mpi/serve_ranks.h). The server's parts (clients, the
// render thread's schedule, the WebSocket protocol, HTTP) are named in
// server_impl.h.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lamina/gl/context.h"
#include "lamina/interaction/interaction_budget.h"
#include "lamina/render/render_session.h"
#include "lamina/serve/protocol.h"
#include "lamina/serve/volume_store.h"

namespace lamina {

// Draws the frames of the server's views, on its render thread only.
class FrameRenderer {
 public:
  virtual ~FrameRenderer() = default;
  // `state` at `quality` (view_frame.h) of `volume` (the store's volume
  // state.volume) with `tf`; throws a lamina::Error, which the client gets
  // as an error frame.
  virtual Frame render(const ViewState& state, const FrameQuality& quality, const std::shared_ptr<const Volume>& volume,
                       const TransferFunction& tf) = 0;
  // The modes it draws (ViewState::mode names); the page offers only these.
  virtual std::vector<std::string> modes() const { return {"slice3d", "slice2d", "splat"}; }
  // The factor of the coarse level it draws slice3d's coarse rungs of
  // volume `index` (loaded: `volume`) from; 1: none (the budget then has no coarse rungs).
  virtual int coarse_factor(int index, const Volume& volume) const = 0;
};

struct ServeParams {
  VolumeStoreParams volumes;
  std::string bind = "127.0.0.1";     // the address to listen on
  int port = 8080;                    // 0: any free port (url() names it)
  int max_clients = 8;                // WebSocket connections at once
  double messages_per_second = 240;   // a client's sustained message rate (bursts of as many are allowed)
  int64_t max_message_bytes = 64 << 10;
  int max_image_size = 4096;          // a view's width and height
  InteractionParams budget;           // each client's frames (budget_ms: the moving view's frame time)
  // A view marked interacting (a pointer held down) rests only this long
  // after its last change, not budget.rest_delay_ms: a drag that pauses
  // starts no refinement that the next move would wait behind.
  double held_rest_ms = 1000;
  int moving_jpeg_quality = 75;       // frames below the full image
  int final_jpeg_quality = 95;        // the full image (4:4:4 chroma)
  std::optional<Backend> backend;     // RenderSession's context; none: EGL, else OSMesa
  int texture_budget_mb = 0;          // texture memory a volume may take (0: the GL limit); beyond it, pages
  // Draws the frames; none: a RenderSession of `backend` with the volumes' coarse levels.
  std::shared_ptr<FrameRenderer> renderer;
};

class Server {
 public:
  // Listens, starts loading the volumes and the render thread. Throws a
  // lamina::Error when the address cannot be bound or no GL context can be made.
  explicit Server(const ServeParams& params);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const;
  const std::string& token() const;
  // The page's address, token included.
  std::string url() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace lamina
