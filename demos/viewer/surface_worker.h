// The viewer's isosurface, extracted off the GL thread (GL-free): the
// slider asks for an isovalue as it moves, the worker extracts one at a time
// and the latest value asked for wins (the ones asked for meanwhile are
// never extracted), so a 256^3 volume follows the slider.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "lamina/surface/isosurface.h"
#include "lamina/volume/volume.h"

namespace lamina {

struct ExtractedSurface {
  double isovalue = 0;
  std::shared_ptr<const surface_mesh> mesh;  // null when the extraction failed
  std::string error;                         // why it failed
  double ms = 0;                             // extraction with normals
};

class SurfaceWorker {
 public:
  SurfaceWorker();
  ~SurfaceWorker();  // waits for the extraction in flight
  SurfaceWorker(const SurfaceWorker&) = delete;
  SurfaceWorker& operator=(const SurfaceWorker&) = delete;

  // The volume later requests extract from (null: none); waits for an
  // extraction in flight, so the old volume may go once it returns, and
  // drops what was asked or finished for the old one.
  void set_volume(std::shared_ptr<const Volume> volume);
  // Asks for the surface at `isovalue`, replacing a request not yet started.
  void request(double isovalue);
  // The newest finished surface, once.
  std::optional<ExtractedSurface> take();
  // A request is waiting or being extracted.
  bool busy() const;

 private:
  void run();

  mutable std::mutex mutex_;
  std::condition_variable wake_;   // a request, or stop
  std::condition_variable idle_;   // an extraction finished
  std::shared_ptr<const Volume> volume_;
  std::optional<double> pending_;
  std::optional<ExtractedSurface> done_;
  bool working_ = false;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace lamina
