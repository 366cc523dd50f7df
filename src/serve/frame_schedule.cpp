// The render thread of a Server: it holds the renderer (and so the GL
// context) and takes the clients in turn, drawing a client's latest view
// only when the client has acknowledged its previous frame (at most one
// frame in flight per client: the latest view wins, nothing queues), at the
// quality its interaction budget picks; PNG downloads go first.
#include <algorithm>
#include <chrono>
#include <limits>

#include "lamina/common/error.h"
#include "lamina/image/image.h"
#include "lamina/serve/jpeg.h"
#include "lamina/serve/server_impl.h"

namespace lamina {

using json = nlohmann::json;

const TransferFunction& Server::Impl::transfer_function(Client& client, const ViewState& state, const Volume& volume) {
  json opacity = json::array();
  for (const OpacityPoint& o : state.opacity) opacity.push_back({o.x, o.alpha});
  const std::string key = dump_json({state.volume, state.preset, opacity});  // exact: JSON keeps every double's digits
  if (!client.tf || key != client.tf_key) {
    client.tf.reset();
    client.tf = store->transfer_function(state.preset, state.opacity, volume);
    client.tf_key = key;
  }
  return *client.tf;
}

std::optional<Server::Impl::Work> Server::Impl::take_work(const std::shared_ptr<Client>& client, double now,
                                                          double& wake_at) {
  const std::lock_guard lock(client->mutex);
  if (client->closing || client->in_flight || !client->state) return std::nullopt;
  std::shared_ptr<const Volume> volume = store->volume(client->state->volume);
  if (!volume) return std::nullopt;
  // A held view has its first frame; its refinement waits for the release or held_rest_ms.
  if (client->drawn && now < client->held_until_ms) {
    wake_at = std::min(wake_at, client->held_until_ms);
    return std::nullopt;
  }
  const std::optional<FrameQuality> quality = client->budget.next_frame(now);
  if (!quality) {
    if (!client->budget.final_shown()) wake_at = std::min(wake_at, client->budget.refine_at_ms());
    return std::nullopt;
  }
  client->in_flight = true;
  client->drawn = true;
  return Work{client, *client->state, client->seq, *quality, std::move(volume)};
}

void Server::Impl::draw(Work& w) {
  Client& client = *w.client;
  try {
    // Step 1: the frame, timed with its encoding (what the budget learns).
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
    // Step 2: its header, numbered for the client's ack.
    json header = {{"type", "frame"},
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
    {
      const std::lock_guard lock(client.mutex);
      client.budget.frame_done(w.quality, ms);
      header["frame"] = ++client.frames;
    }
    client.send({binary_message(dump_json(header), bytes), true, true, {}});
  } catch (const Error& e) {
    {
      // A view that cannot be drawn is not refined either (one error frame
      // for it): the client's next view is drawn.
      const std::lock_guard lock(client.mutex);
      client.in_flight = false;
      if (client.seq == w.seq) client.state.reset();
    }
    client.send_text(error_message(e.what(), w.seq));
  }
}

void Server::Impl::draw_png(PngJob& job) {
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

std::future<std::string> Server::Impl::request_png(const ViewState& state) {
  auto job = std::make_shared<PngJob>();
  job->state = state;
  std::future<std::string> png = job->png.get_future();
  {
    const std::lock_guard lock(render_mutex);
    png_jobs.push_back(job);
    ++generation;
  }
  render_wake.notify_one();
  return png;
}

void Server::Impl::render_loop() {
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
    // Nothing due: sleep until a client's refinement is, or something changes.
    std::unique_lock lock(render_mutex);
    const double wait = std::clamp(wake_at - now_ms(), 1.0, 1000.0);
    render_wake.wait_for(lock, std::chrono::duration<double, std::milli>(wait),
                         [&] { return stopping || generation != seen; });
  }
}

}  // namespace lamina
