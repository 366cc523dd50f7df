#include "lamina/interaction/interaction_budget.h"

#include <algorithm>
#include <cmath>

namespace lamina {

namespace {

constexpr double kDivisors[] = {1, 1.5, 2, 3, 4, 6, 8};
constexpr double kSampleFactors[] = {1, 2, 4, 8, 16};
// Before any frame is measured, a moving view starts here (1/16 of the work)
// and a resting one at the full image.
constexpr double kFirstMovingWork = 1.0 / 16;

double median_of(std::deque<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace

std::vector<FrameQuality> quality_ladder(const InteractionParams& params) {
  const double max_factor = std::max(params.max_sample_factor, double(params.coarse_factor));
  std::vector<FrameQuality> ladder;
  for (const double divisor : kDivisors) {
    if (divisor > params.max_image_divisor) continue;
    for (const double factor : kSampleFactors) {
      if (factor > max_factor) continue;
      ladder.push_back({divisor, factor, params.coarse_factor > 1 && factor >= params.coarse_factor});
    }
  }
  std::stable_sort(ladder.begin(), ladder.end(), [](const FrameQuality& a, const FrameQuality& b) {
    if (a.work() != b.work()) return a.work() > b.work();
    return a.image_divisor < b.image_divisor;
  });
  return ladder;
}

int reduced_size(int size, const FrameQuality& quality) {
  return std::max(1, int(std::lround(double(size) / quality.image_divisor)));
}

InteractionBudget::InteractionBudget(const InteractionParams& params)
    : params_(params), ladder_(quality_ladder(params)) {}

void InteractionBudget::changed(double now_ms, double full_pixels) {
  if (full_pixels > 0) pixels_ = full_pixels;
  stale_ = true;
  last_change_ms_ = now_ms;
}

bool InteractionBudget::moving(double now_ms) const { return now_ms - last_change_ms_ < params_.rest_delay_ms; }

std::optional<double> InteractionBudget::ms_per_work(bool coarse) const {
  const std::deque<double>& own = coarse ? coarse_costs_ : fine_costs_;
  const std::deque<double>& other = coarse ? fine_costs_ : coarse_costs_;
  if (!own.empty()) return median_of(own);
  if (!other.empty()) return median_of(other);
  return std::nullopt;
}

double InteractionBudget::predicted_ms(const FrameQuality& quality) const {
  const std::optional<double> rate = ms_per_work(quality.coarse);
  return rate ? *rate * quality.work() * pixels_ : 0.0;
}

// The finest rung predicted to take at most `ms`, else the coarsest.
const FrameQuality& InteractionBudget::within(double ms) const {
  for (const FrameQuality& rung : ladder_)
    if (predicted_ms(rung) <= ms) return rung;
  return ladder_.back();
}

std::optional<FrameQuality> InteractionBudget::next_frame(double now_ms) {
  std::optional<FrameQuality> next;
  const bool measured = ms_per_work(false).has_value();
  if (stale_) {
    // A changed scene: the first frame fits the budget, moving or not, so a
    // click answers as fast as a drag; refinement follows at rest.
    if (measured) {
      next = within(params_.budget_ms);
    } else if (moving(now_ms)) {
      const auto first = std::find_if(ladder_.begin(), ladder_.end(),
                                      [](const FrameQuality& q) { return q.work() <= kFirstMovingWork; });
      next = first == ladder_.end() ? ladder_.back() : *first;
    } else {
      next = ladder_.front();
    }
  } else {
    if (!shown_ || shown_->full() || moving(now_ms)) return std::nullopt;
    // Refinement: the finest rung within refine_growth times the shown one's
    // cost, and always a finer one than shown.
    const auto shown = std::find(ladder_.begin(), ladder_.end(), *shown_);
    const double limit = std::max(params_.budget_ms, params_.refine_growth * predicted_ms(*shown_));
    auto pick = std::find(ladder_.begin(), ladder_.end(), within(limit));
    if (pick >= shown) pick = shown == ladder_.begin() ? shown : shown - 1;
    next = *pick;
  }
  stale_ = false;
  shown_ = next;
  return next;
}

void InteractionBudget::frame_done(const FrameQuality& quality, double ms) {
  if (!(ms > 0) || !std::isfinite(ms)) return;
  std::deque<double>& costs = quality.coarse ? coarse_costs_ : fine_costs_;
  costs.push_back(ms / (quality.work() * pixels_));
  while (int(costs.size()) > std::max(1, params_.history)) costs.pop_front();
}

void InteractionBudget::reset_costs() {
  fine_costs_.clear();
  coarse_costs_.clear();
}

}  // namespace lamina
