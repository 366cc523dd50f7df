// The interaction budget against scripted clocks and frame costs: a scene
// whose full image costs full_ms costs full_ms * work at any rung (plus a
// fixed overhead where a test says so).
#include "lamina/interaction/interaction_budget.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace lamina {
namespace {

struct Scene {
  double full_ms = 1600;
  double overhead_ms = 0;
  double coarse_ratio = 1;  // a coarse rung's cost against a fine one of equal work
  double cost(const FrameQuality& q) const {
    return overhead_ms + full_ms * q.work() * (q.coarse ? coarse_ratio : 1);
  }
};

// Draws every due frame at clock `now` (advanced by each frame's cost) until
// none is due or `until` is reached; returns the qualities drawn.
std::vector<FrameQuality> run_until(InteractionBudget& budget, const Scene& scene, double& now, double until) {
  std::vector<FrameQuality> drawn;
  while (now < until) {
    const std::optional<FrameQuality> q = budget.next_frame(now);
    if (!q) break;
    const double ms = scene.cost(*q);
    budget.frame_done(*q, ms);
    now += ms;
    drawn.push_back(*q);
  }
  return drawn;
}

// Rests until refinement is due, then refines; the last step is the full image.
std::vector<FrameQuality> refine_to_full(InteractionBudget& budget, const Scene& scene, double& now) {
  now = budget.refine_at_ms();
  const std::vector<FrameQuality> steps = run_until(budget, scene, now, now + 60000);
  EXPECT_FALSE(steps.empty());
  if (!steps.empty()) {
    EXPECT_TRUE(steps.back().full());
  }
  return steps;
}

// A drag: a change every event_ms for duration_ms, each followed by the due frame.
std::vector<std::pair<FrameQuality, double>> drag(InteractionBudget& budget, const Scene& scene, double& now,
                                                  double duration_ms, double event_ms = 16) {
  std::vector<std::pair<FrameQuality, double>> frames;
  const double end = now + duration_ms;
  double next_event = now;
  while (now < end) {
    if (now >= next_event) {
      budget.changed(now);
      next_event = now + event_ms;
    }
    const std::optional<FrameQuality> q = budget.next_frame(now);
    if (!q) {
      now = next_event;
      continue;
    }
    const double ms = scene.cost(*q);
    budget.frame_done(*q, ms);
    frames.push_back({*q, ms});
    now += ms;
  }
  return frames;
}

TEST(QualityLadder, RunsFromTheFullImageDownByWork) {
  const std::vector<FrameQuality> ladder = quality_ladder({});
  ASSERT_GE(ladder.size(), 10u);
  EXPECT_TRUE(ladder.front().full());
  for (size_t i = 1; i < ladder.size(); ++i) EXPECT_GE(ladder[i - 1].work(), ladder[i].work()) << i;
  EXPECT_EQ(ladder.back().image_divisor, 8);
  EXPECT_EQ(ladder.back().sample_factor, 4);
  for (const FrameQuality& q : ladder) EXPECT_FALSE(q.coarse);
}

TEST(QualityLadder, RungsWithTheCoarseLevelsFactorDrawIt) {
  InteractionParams params;
  params.coarse_factor = 4;
  for (const FrameQuality& q : quality_ladder(params)) EXPECT_EQ(q.coarse, q.sample_factor >= 4);
  params.coarse_factor = 8;  // beyond max_sample_factor: its rungs still exist
  const std::vector<FrameQuality> ladder = quality_ladder(params);
  EXPECT_TRUE(std::any_of(ladder.begin(), ladder.end(), [](const FrameQuality& q) { return q.coarse; }));
}

TEST(QualityLadder, ReducedSizeRoundsAndKeepsAPixel) {
  EXPECT_EQ(reduced_size(1024, {4, 1, false}), 256);
  EXPECT_EQ(reduced_size(720, {1.5, 1, false}), 480);
  EXPECT_EQ(reduced_size(3, {8, 1, false}), 1);
}

TEST(InteractionBudget, ADragFitsTheBudgetAtTheFinestRungThatDoes) {
  InteractionBudget budget;
  const Scene scene;
  double now = 0;
  const auto frames = drag(budget, scene, now, 3000);
  ASSERT_GT(frames.size(), 20u);
  // After the first measured frame the model is exact: every frame fits and
  // the next finer rung would not.
  const std::vector<FrameQuality>& ladder = budget.ladder();
  for (size_t i = 1; i < frames.size(); ++i) {
    EXPECT_LE(frames[i].second, budget.params().budget_ms) << i;
    const auto rung = std::find(ladder.begin(), ladder.end(), frames[i].first);
    ASSERT_NE(rung, ladder.begin());
    EXPECT_GT(scene.cost(*(rung - 1)), budget.params().budget_ms) << i;
  }
}

TEST(InteractionBudget, RestRefinesToTheFullImageWithinAGeometricSum) {
  InteractionBudget budget;
  const Scene scene;
  double now = 0;
  drag(budget, scene, now, 1000);
  const double released = now;
  EXPECT_FALSE(budget.next_frame(now).has_value()) << "no refinement before the view rests";
  const std::vector<FrameQuality> steps = refine_to_full(budget, scene, now);
  EXPECT_TRUE(budget.final_shown());
  for (size_t i = 1; i < steps.size(); ++i) EXPECT_GT(steps[i].work(), steps[i - 1].work()) << i;
  // 1 + 1 / (growth - 1) times the full frame, and the rest delay.
  const double growth = budget.params().refine_growth;
  EXPECT_LE(now - released, budget.params().rest_delay_ms + scene.full_ms * (1 + 1 / (growth - 1)) + 1e-6);
  EXPECT_LE(steps.size(), 5u);
  EXPECT_FALSE(budget.next_frame(now + 10000).has_value()) << "nothing after the full image";
}

TEST(InteractionBudget, ACheapSceneMovesAtFullQuality) {
  InteractionBudget budget;
  Scene scene;
  scene.full_ms = 20;
  double now = 0;
  const auto frames = drag(budget, scene, now, 500);
  for (size_t i = 1; i < frames.size(); ++i) EXPECT_TRUE(frames[i].first.full()) << i;
}

TEST(InteractionBudget, ACostlierSceneDropsARungWithinHalfTheHistory) {
  InteractionBudget budget;
  Scene scene;
  double now = 0;
  drag(budget, scene, now, 1000);
  scene.full_ms *= 4;  // shading switched on mid-drag
  const auto frames = drag(budget, scene, now, 3000);
  const size_t settle = size_t(budget.params().history / 2 + 1);
  ASSERT_GT(frames.size(), settle + 5);
  for (size_t i = settle; i < frames.size(); ++i) EXPECT_LE(frames[i].second, budget.params().budget_ms) << i;
}

TEST(InteractionBudget, AnOverheadIsLearnedFromTheFramesDrawn) {
  // The model has no overhead term; the median of measured ms / work keeps
  // a frame with a fixed cost within twice the budget and refinement exact.
  InteractionBudget budget;
  Scene scene;
  scene.overhead_ms = 30;
  double now = 0;
  const auto frames = drag(budget, scene, now, 3000);
  for (size_t i = budget.params().history; i < frames.size(); ++i)
    EXPECT_LE(frames[i].second, 2 * budget.params().budget_ms) << i;
  refine_to_full(budget, scene, now);
}

TEST(InteractionBudget, AClickAtRestIsAnsweredWithinBudgetThenRefined) {
  InteractionBudget budget;
  const Scene scene;
  double now = 0;
  EXPECT_TRUE(budget.next_frame(now)->full()) << "unmeasured and at rest: the full image";
  budget.frame_done(budget.ladder().front(), scene.full_ms);
  now += scene.full_ms + 5000;
  budget.changed(now);  // a toggle
  const std::optional<FrameQuality> first = budget.next_frame(now);
  ASSERT_TRUE(first);
  EXPECT_LE(scene.cost(*first), budget.params().budget_ms);
  budget.frame_done(*first, scene.cost(*first));
  refine_to_full(budget, scene, now);
}

TEST(InteractionBudget, UnmeasuredMovingStartsSmall) {
  InteractionBudget budget;
  budget.changed(0);
  const std::optional<FrameQuality> q = budget.next_frame(1);
  ASSERT_TRUE(q);
  EXPECT_LE(q->work(), 1.0 / 16);
}

TEST(InteractionBudget, TheCoarseLevelIsModelledOnItsOwn) {
  InteractionParams params;
  params.coarse_factor = 4;
  InteractionBudget budget(params);
  Scene scene;
  scene.full_ms = 12800;     // a large volume
  scene.coarse_ratio = 0.25; // its coarse level reads a 64x smaller texture
  double now = 0;
  const auto frames = drag(budget, scene, now, 5000);
  ASSERT_GT(frames.size(), 20u);
  bool used_coarse = false;
  for (size_t i = frames.size() / 2; i < frames.size(); ++i) {
    EXPECT_LE(frames[i].second, params.budget_ms) << i;
    used_coarse |= frames[i].first.coarse;
  }
  EXPECT_TRUE(used_coarse);
  EXPECT_NEAR(budget.predicted_ms({2, 4, true}), scene.cost({2, 4, true}), 1e-9);
}

TEST(InteractionBudget, CostsAreLearntPerPixel) {
  InteractionBudget budget;
  budget.changed(0, 256 * 256);
  budget.frame_done(*budget.next_frame(1000), 40);  // the full 256^2 image at rest: 40 ms
  budget.changed(2000, 512 * 512);                 // the view grows 4 times
  EXPECT_NEAR(budget.predicted_ms({1, 1, false}), 160, 1e-9);
  EXPECT_LE(budget.predicted_ms(*budget.next_frame(2001)), budget.params().budget_ms);
}

TEST(InteractionBudget, ResetCostsForgetsTheModel) {
  InteractionBudget budget;
  budget.frame_done({2, 2, false}, 50);
  EXPECT_GT(budget.predicted_ms({1, 1, false}), 0);
  budget.reset_costs();
  EXPECT_EQ(budget.predicted_ms({1, 1, false}), 0);
  budget.frame_done({2, 2, false}, -1);  // not a measurement
  EXPECT_EQ(budget.predicted_ms({1, 1, false}), 0);
}

}  // namespace
}  // namespace lamina
