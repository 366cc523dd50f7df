// `lamina serve`'s default FrameRenderer: one RenderSession on the render
// thread, and the volume's coarse level for the budget's coarse rungs
// (render/coarse_render.h: the same camera, transfer function and sampling
// rule, so it looks like a blurred copy of the full image).
#pragma once

#include <optional>

#include "lamina/serve/server.h"

namespace lamina {

class SessionRenderer final : public FrameRenderer {
 public:
  SessionRenderer(std::optional<Backend> backend, int texture_budget_mb, const VolumeStore& store)
      : session_(backend), texture_budget_mb_(texture_budget_mb), store_(store) {}

  int coarse_factor(int index, const Volume&) const override { return store_.coarse_factor(index); }
  Frame render(const ViewState& state, const FrameQuality& quality, const std::shared_ptr<const Volume>& volume,
               const TransferFunction& tf) override;

 private:
  RenderSession session_;
  int texture_budget_mb_ = 0;
  const VolumeStore& store_;
};

}  // namespace lamina
