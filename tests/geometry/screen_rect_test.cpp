// Pixel rectangles of boxes on a camera's screen (geometry/screen_rect.h).
#include <gtest/gtest.h>

#include "lamina/geometry/screen_rect.h"

namespace lamina {
namespace {

// An orthographic camera on +Z looking at the origin, 2 world units high on 100 x 100 pixels.
Camera ortho() {
  Camera c;
  c.eye = {0, 0, 10};
  c.forward = {0, 0, -1};
  c.right = {1, 0, 0};
  c.up = {0, 1, 0};
  c.half_height = 1;
  c.width = c.height = 100;
  return c;
}

TEST(ScreenRect, HoldsTheBoxsProjectionWithAPixelToSpare) {
  // x in [-0.5, 0.5] is pixels 25..75, y in [0, 0.5] pixels 50..75.
  const glm::ivec4 r = screen_rect(ortho(), Box{{-0.5, 0, -1}, {0.5, 0.5, 1}}, 0);
  EXPECT_EQ(r, glm::ivec4(24, 49, 52, 27));
  // A margin grows the box before the projection; the viewport clamps.
  EXPECT_EQ(screen_rect(ortho(), Box{{-0.5, 0, -1}, {0.5, 0.5, 1}}, 0.5), glm::ivec4(0, 24, 100, 76));
}

TEST(ScreenRect, ACornerBehindAPerspectiveEyeTakesTheViewport) {
  Camera c = ortho();
  c.perspective = true;
  EXPECT_EQ(screen_rect(c, Box{{-1, -1, -1}, {1, 1, 20}}, 0), glm::ivec4(0, 0, 100, 100));
}

TEST(ScreenRect, UnionAndIntersection) {
  const glm::ivec4 a(0, 0, 10, 10), b(5, 5, 10, 10), none(3, 3, 0, 4);
  EXPECT_EQ(rect_union(a, b), glm::ivec4(0, 0, 15, 15));
  EXPECT_EQ(rect_union(none, b), b);
  EXPECT_EQ(rect_intersection(a, b), glm::ivec4(5, 5, 5, 5));
  EXPECT_TRUE(is_empty(rect_intersection(a, glm::ivec4(20, 20, 5, 5))));
  EXPECT_TRUE(is_empty(none));
}

}  // namespace
}  // namespace lamina
