#include "lamina/serve/session_renderer.h"

#include "lamina/render/coarse_render.h"
#include "lamina/serve/view_frame.h"

namespace lamina {

Frame SessionRenderer::render(const ViewState& state, const FrameQuality& quality,
                              const std::shared_ptr<const Volume>& volume, const TransferFunction& tf) {
  FrameParams params = view_frame_params(state, *volume, quality);
  params.render.texture_budget_mb = texture_budget_mb_;
  if (quality.coarse && params.mode == RenderMode::slice3d && !tf.categorical)
    if (const std::shared_ptr<const Volume> coarse = store_.coarse(state.volume))
      return session_.render(coarse, coarse_transfer_function(tf, *volume), params);
  return session_.render(volume, tf, params);
}

}  // namespace lamina
