#version 330 core
// The occlusion map of early splat elimination (Mueller et al. 1999): one
// texel per tile of u_tile x u_tile image pixels, the least opacity of the
// image so far over the tile (pixels past the image's edge count as opaque:
// nothing is drawn there). A kernel whose cut lies in tiles that are all
// nearly opaque can change no pixel by more than what they let through, so
// splat_field.vert.glsl drops it before it is rasterised.
uniform sampler2D u_image;
uniform int u_tile;

out vec4 frag_color;

void main() {
  ivec2 size = textureSize(u_image, 0);
  ivec2 first = ivec2(gl_FragCoord.xy) * u_tile;
  ivec2 last = min(first + u_tile, size);
  float least = 1.0;
  for (int y = first.y; y < last.y; ++y)
    for (int x = first.x; x < last.x; ++x) least = min(least, texelFetch(u_image, ivec2(x, y), 0).a);
  frag_color = vec4(least, 0.0, 0.0, 1.0);
}
