#include "lamina/serve/volume_store.h"

#include <algorithm>
#include <filesystem>

#include "lamina/common/error.h"
#include "lamina/paging/coarse_level.h"
#include "lamina/volume/phantoms.h"

namespace lamina {

namespace {

// Thrown from the progress callback to end a load when the server stops.
struct Stopped {};

}  // namespace

std::string served_volume_name(const std::string& path) {
  if (path.empty()) return "phantom:marschner-lobb";
  if (path.rfind("phantom:", 0) == 0) return path;
  const std::filesystem::path p(path);
  const std::string name = p.filename().string();
  return name.empty() ? p.parent_path().filename().string() : name;
}

std::string without_path(std::string message, const std::string& path) {
  if (path.empty()) return message;
  const std::string name = served_volume_name(path);
  for (size_t at = message.find(path); at != std::string::npos; at = message.find(path, at + name.size()))
    message.replace(at, path.size(), name);
  return message;
}

Volume load_served_volume(const std::string& path, const std::optional<RawParams>& raw, const ReadParams& read) {
  if (path.empty() || path.rfind("phantom:", 0) == 0) return make_phantom(path.empty() ? "marschner-lobb" : path.substr(8));
  return read_volume(path, raw, read);
}

VolumeStore::VolumeStore(VolumeStoreParams params, std::function<void(int)> on_change)
    : params_(std::move(params)), on_change_(std::move(on_change)) {
  for (size_t i = 0; i < params_.paths.size(); ++i) {
    auto slot = std::make_unique<Slot>();
    slot->path = params_.paths[i];
    slot->info.index = int(i);
    slot->info.name = served_volume_name(slot->path);
    slot->info.phase = "waiting";
    slots_.push_back(std::move(slot));
  }
  preset_names_ = preset_names();
  preset_names_.push_back("auto");
  for (const std::string& file : params_.preset_files)
    for (TransferFunction& tf : load_preset_collection(file)) {
      if (std::find(preset_names_.begin(), preset_names_.end(), tf.name) != preset_names_.end()) continue;
      preset_names_.push_back(tf.name);
      collection_.push_back(std::move(tf));
    }
}

VolumeStore::~VolumeStore() {
  stopping_ = true;
  if (loader_.joinable()) loader_.join();
}

void VolumeStore::start() {
  loader_ = std::thread([this] { load_all(); });
}

void VolumeStore::load_all() {
  for (auto& slot : slots_) {
    if (stopping_) return;
    load(*slot);
  }
}

void VolumeStore::report(int index, const std::function<void(VolumeInfo&)>& update) {
  {
    const std::lock_guard lock(slots_[size_t(index)]->mutex);
    update(slots_[size_t(index)]->info);
  }
  if (on_change_) on_change_(index);
}

void VolumeStore::load(Slot& slot) {
  const int index = slot.info.index;
  const ProgressFn progress = [&](std::string_view phase, double fraction) {
    if (stopping_) throw Stopped{};
    report(index, [&](VolumeInfo& info) {
      info.phase = phase;
      info.fraction = fraction;
    });
  };
  try {
    report(index, [](VolumeInfo& info) { info.phase = "reading"; });
    ReadParams read = params_.read;
    read.progress = progress;
    const std::string& path = slot.path;
    auto volume = std::make_shared<const Volume>(load_served_volume(path, params_.raw, read));
    report(index, [](VolumeInfo& info) {
      info.phase = "histogram";
      info.fraction = 0;
    });
    auto histogram = std::make_shared<const Histogram>(make_histogram(*volume));
    std::shared_ptr<const Volume> coarse;
    const int factor = params_.coarse_factor == 0 ? coarse_level_factor(volume->dims) : params_.coarse_factor;
    if (factor > 1) coarse = std::make_shared<const Volume>(make_coarse_level(*volume, {.factor = factor, .progress = progress}));
    {
      const std::lock_guard lock(slot.mutex);
      slot.volume = volume;
      slot.histogram = histogram;
      slot.coarse = coarse;
      slot.coarse_factor = factor;
      slot.info.loaded = true;
      slot.info.phase.clear();
      slot.info.fraction = 1;
      slot.info.dims = volume->dims;
      slot.info.spacing = volume->spacing;
      slot.info.range = histogram->range;
    }
    if (on_change_) on_change_(index);
  } catch (const Stopped&) {
  } catch (const Error& e) {
    report(index, [&](VolumeInfo& info) {
      info.error = without_path(e.what(), slot.path);
      info.phase.clear();
    });
  }
}

VolumeInfo VolumeStore::info(int index) const {
  const std::lock_guard lock(slots_.at(size_t(index))->mutex);
  return slots_[size_t(index)]->info;
}

std::shared_ptr<const Volume> VolumeStore::volume(int index) const {
  const std::lock_guard lock(slots_.at(size_t(index))->mutex);
  return slots_[size_t(index)]->volume;
}

std::shared_ptr<const Histogram> VolumeStore::histogram(int index) const {
  const std::lock_guard lock(slots_.at(size_t(index))->mutex);
  return slots_[size_t(index)]->histogram;
}

std::shared_ptr<const Volume> VolumeStore::coarse(int index) const {
  const std::lock_guard lock(slots_.at(size_t(index))->mutex);
  return slots_[size_t(index)]->coarse;
}

int VolumeStore::coarse_factor(int index) const {
  const std::lock_guard lock(slots_.at(size_t(index))->mutex);
  return slots_[size_t(index)]->coarse_factor;
}

TransferFunction VolumeStore::transfer_function(const std::string& name, const std::vector<OpacityPoint>& opacity,
                                                const Volume& volume) const {
  PlacementParams placement;
  placement.opacity = opacity;
  const auto found = std::find_if(collection_.begin(), collection_.end(),
                                  [&](const TransferFunction& tf) { return tf.name == name; });
  if (found != collection_.end()) return place_on_volume(*found, volume, placement);
  // Built-in names only: resolve_transfer_function would also read a file of that name.
  if (name.empty() || name == "auto" || make_preset(name, volume)) return resolve_transfer_function(name, volume, placement);
  throw Error(ErrorKind::bad_input, "preset: not one of the server's presets");
}

}  // namespace lamina
