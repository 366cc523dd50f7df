// The interaction budget: which quality each frame is drawn at, so a moving
// view (camera or transfer function being dragged) stays interactive and a
// view at rest becomes the full image. GL-free; the viewer and `lamina
// serve` share it, and tests drive it with injected clocks and frame times.
//
//   InteractionBudget budget;                     // InteractionParams: budget_ms = 100
//   budget.changed(now_ms());                     // the camera moved
//   while (auto quality = budget.next_frame(now_ms())) {
//     const double ms = draw(*quality);           // width / image_divisor, sample distance * sample_factor
//     budget.frame_done(*quality, ms);
//   }                                             // nullopt: wait for an event, or until refine_at_ms()
//
// A quality is a rung of a ladder ordered by the work it takes, relative to
// the full image: work = 1 / (image_divisor^2 * sample_factor) (pixels times
// samples per ray). The cost of a frame is modelled as
//   ms = ms_per_work * work * pixels,
// with pixels the full image's (as changed() last gave it) and ms_per_work
// the median of the recent frames' measured ms / (work * pixels) (one
// estimate for the full-resolution volume, one for its coarse level, which
// reads a smaller texture). While the view moves, each frame takes the finest
// rung predicted within budget_ms. Once the view has rested rest_delay_ms,
// refinement climbs the ladder: each step the finest rung predicted within
// refine_growth times the last one's cost (at least budget_ms), ending with
// the full image, so the time to it is a geometric sum, about 1 + 1 /
// (refine_growth - 1) times the full frame's own.
#pragma once

#include <deque>
#include <optional>
#include <vector>

namespace lamina {

// What a frame gives up against the full image.
struct FrameQuality {
  double image_divisor = 1;  // rendered at width / image_divisor x height / image_divisor, then upsampled
  double sample_factor = 1;  // the sample distance times this (fewer slices)
  // Drawn from the volume's coarse level (a volume 1/coarse_factor a side):
  // its sample distance is already coarse_factor times the full volume's, so
  // the renderer's own factor is sample_factor / coarse_factor.
  bool coarse = false;

  bool full() const { return image_divisor == 1 && sample_factor == 1 && !coarse; }
  double work() const { return 1.0 / (image_divisor * image_divisor * sample_factor); }
  bool operator==(const FrameQuality&) const = default;
};

struct InteractionParams {
  double budget_ms = 100;        // a moving view's frame time
  double rest_delay_ms = 150;    // no change for this long: the view rests and refines
  double refine_growth = 4;      // each refinement step may cost this many times the last
  double max_image_divisor = 8;  // the smallest image is 1/8 a side
  double max_sample_factor = 4;  // the fewest samples are 1/4
  // The coarse level's factor (1/coarse_factor a side; 1: none). Rungs with
  // sample_factor >= coarse_factor are drawn from it.
  int coarse_factor = 1;
  int history = 8;               // frames in each cost estimate
};

// The rungs, finest (the full image) first, by decreasing work; equal work
// keeps the sharper image (the smaller divisor) first.
std::vector<FrameQuality> quality_ladder(const InteractionParams& params);

// The size a frame of `quality` is drawn at for a full image of width x height (each at least 1).
int reduced_size(int size, const FrameQuality& quality);

class InteractionBudget {
 public:
  explicit InteractionBudget(const InteractionParams& params = {});

  const InteractionParams& params() const { return params_; }
  const std::vector<FrameQuality>& ladder() const { return ladder_; }

  // The scene changed at now_ms (camera, transfer function, size, mode...):
  // the shown image is stale. full_pixels: the full image's width x height
  // (0 keeps the last; costs are learnt per pixel, so a resized view keeps its model).
  void changed(double now_ms, double full_pixels = 0);
  // The quality of the next frame, or nullopt when none is due: the full
  // image is shown, or the view has not yet rested since its last frame.
  std::optional<FrameQuality> next_frame(double now_ms);
  // Records a frame of `quality` that took `ms` (what the caller measured,
  // readback and encoding included).
  void frame_done(const FrameQuality& quality, double ms);
  // Forgets the measured costs (a new volume, mode or shading: another cost per work).
  void reset_costs();

  // The view is moving: changed within rest_delay_ms of now_ms.
  bool moving(double now_ms) const;
  // When the next refinement step is due (ms on the caller's clock); only
  // meaningful while !final_shown().
  double refine_at_ms() const { return last_change_ms_ + params_.rest_delay_ms; }
  // The last frame drawn is the full image of the current scene.
  bool final_shown() const { return !stale_ && shown_ && shown_->full(); }
  // The cost model's prediction for `quality` (0 before any measurement).
  double predicted_ms(const FrameQuality& quality) const;

 private:
  const FrameQuality& within(double ms) const;
  std::optional<double> ms_per_work(bool coarse) const;

  InteractionParams params_;
  std::vector<FrameQuality> ladder_;
  std::deque<double> fine_costs_, coarse_costs_;  // recent ms / (work * pixels)
  bool stale_ = true;
  double last_change_ms_ = -1e300;
  std::optional<FrameQuality> shown_;  // the last frame's quality, for this scene
  double pixels_ = 1;
};

}  // namespace lamina
