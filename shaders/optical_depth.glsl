// Shared by the compositing shaders, which include it by name (the include
// line is resolved by shader_source, src/gl/shaders.h).

// 1 - exp(-x) without the cancellation of small x.
float opacity(float x) {
  return x < 1e-3 ? x * (1.0 - x * (0.5 - x / 6.0)) : 1.0 - exp(-x);
}

// The part of a gap between two planes that goes to the one whose depth in
// the chord is `mine` (the other's is `theirs`).
float share(float mine, float theirs, float d) {
  float a = clamp(mine, 0.0, 0.5 * d), b = clamp(theirs, 0.0, 0.5 * d);
  return a + b > 0.0 ? a / (a + b) : 0.5;
}
