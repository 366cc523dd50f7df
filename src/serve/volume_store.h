// The volumes `lamina serve` was started with, loaded one after another on
// a thread of their own while the server already answers, and the presets
// its clients may choose from: lamina's built-in ones and those of the
// ParaView preset files given with --presets. Clients name a volume by its
// index here and a preset by its name in presets(); nothing else is reachable.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/histogram.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/volume.h"

namespace lamina {

struct VolumeStoreParams {
  std::vector<std::string> paths;        // files, folders or phantom:NAME, as `lamina render` takes them
  std::optional<RawParams> raw;
  ReadParams read;
  std::vector<std::string> preset_files; // ParaView preset JSON files
  // The coarse level (paging/coarse_level.h) drawn for the interaction
  // budget's coarse rungs while a view moves: 0, by size (volumes above
  // kCoarseLevelMinVoxels, coarse_level_factor); 1, none; else this factor.
  int coarse_factor = 0;
};

// What a client may know about a volume: its file's name, never the folder.
struct VolumeInfo {
  int index = 0;
  std::string name;
  bool loaded = false;
  std::string error;       // why it could not be loaded
  std::string phase;       // while loading: "reading", "histogram", ...
  double fraction = 0;
  glm::ivec3 dims{0};
  glm::dvec3 spacing{1.0};
  ValueRange range;
};

// A volume argument as `lamina serve` reads it: a file or folder, or
// phantom:NAME (empty: the Marschner-Lobb phantom).
Volume load_served_volume(const std::string& path, const std::optional<RawParams>& raw, const ReadParams& read);

// What a client may be told of `path`: its file's name, never the folder
// (phantom:NAME as it is).
std::string served_volume_name(const std::string& path);
// `message` with every mention of `path` replaced by its served name, so an
// error about a volume reaches clients without the server's folders.
std::string without_path(std::string message, const std::string& path);

class VolumeStore {
 public:
  // `on_change(index)` hears every change of a volume's VolumeInfo (progress,
  // loaded, failed), from the loading thread. Preset files are read at once
  // (a bad one throws); volumes are loaded by start().
  VolumeStore(VolumeStoreParams params, std::function<void(int)> on_change);
  ~VolumeStore();
  void start();

  int count() const { return int(slots_.size()); }
  VolumeInfo info(int index) const;
  // The loaded volume and its histogram, or null while it loads or after it failed.
  std::shared_ptr<const Volume> volume(int index) const;
  std::shared_ptr<const Histogram> histogram(int index) const;
  // The loaded volume's coarse level (null: none) and its factor (1: none).
  std::shared_ptr<const Volume> coarse(int index) const;
  int coarse_factor(int index) const;

  // lamina's preset names, then the preset files' (a name taken already is skipped).
  const std::vector<std::string>& presets() const { return preset_names_; }
  // The transfer function preset `name` (empty: the volume's default) with
  // `opacity` (empty: the preset's own) on `volume`.
  TransferFunction transfer_function(const std::string& name, const std::vector<OpacityPoint>& opacity,
                                     const Volume& volume) const;

 private:
  struct Slot {
    std::string path;
    mutable std::mutex mutex;
    VolumeInfo info;
    std::shared_ptr<const Volume> volume;
    std::shared_ptr<const Histogram> histogram;
    std::shared_ptr<const Volume> coarse;
    int coarse_factor = 1;
  };
  void load_all();
  void load(Slot& slot);
  void report(int index, const std::function<void(VolumeInfo&)>& update);

  VolumeStoreParams params_;
  std::function<void(int)> on_change_;
  std::vector<std::unique_ptr<Slot>> slots_;
  std::vector<std::string> preset_names_;
  std::vector<TransferFunction> collection_;  // the preset files' presets
  std::atomic<bool> stopping_{false};
  std::thread loader_;
};

}  // namespace lamina
