// Pixel rectangles on a camera's screen: where a box lands, for scissors and
// for the parts of a frame a renderer touches (slice3d's marking passes,
// splat's sheets). A rectangle is (x, y, width, height) in window pixels,
// row 0 at the bottom as GL counts them; a width or height of 0 holds none.
#pragma once

#include <glm/glm.hpp>

#include "lamina/geometry/box.h"
#include "lamina/geometry/camera.h"

namespace lamina {

// The pixel rectangle that `box`, grown by `margin`, covers on the screen of
// `camera` (both in the same frame), with a pixel to spare on every side;
// the whole viewport where a corner is not in front of a perspective eye.
glm::ivec4 screen_rect(const Camera& camera, const Box& box, double margin);

bool is_empty(const glm::ivec4& rect);
// The smallest rectangle holding both.
glm::ivec4 rect_union(const glm::ivec4& a, const glm::ivec4& b);
glm::ivec4 rect_intersection(const glm::ivec4& a, const glm::ivec4& b);

}  // namespace lamina
