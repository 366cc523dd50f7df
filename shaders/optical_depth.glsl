// Functions the compositing shaders share; they include this file by name
// (the include line is resolved by shader_source, src/gl/shaders.h).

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

// The stretch, along the plane normal, of its ray that a plane stands for:
// half the gap to each neighbouring plane, split by `share` near the ray's
// ends; without a neighbour (the first or last plane the ray meets) the whole
// distance `before` back to the ray's start or `after` on to its end.
float plane_stretch(float before, float after, bool has_previous, bool has_next, float d) {
  float lower = has_previous ? d * share(after, before - d, d) : before;
  float upper = has_next ? d * share(before, after - d, d) : after;
  return lower + upper;
}

// Blinn-Phong headlight on a premultiplied sample: C (ka + kd n.l) + ks (n.l)^p A,
// k = (ka, kd, ks, p), the normal against the gradient g; below `threshold`
// there is no normal and the sample gets ka + kd. `l` points to the eye.
vec3 headlight(vec3 color, float alpha, vec3 g, float threshold, vec3 l, vec4 k) {
  float g_length = length(g);
  if (g_length < threshold) return color * (k.x + k.y);
  float n_dot_l = max(dot(-g / g_length, l), 0.0);
  return color * (k.x + k.y * n_dot_l) + k.z * pow(n_dot_l, k.w) * alpha;
}
