// Axis-aligned stacks of 2D textures for the slice2d mode: for axis a, layer l
// holds the volume's samples with index l along a, so the stack needs no 3D
// texture and a volume past GL_MAX_3D_TEXTURE_SIZE still renders.
//
// A stack is a GL_TEXTURE_2D_ARRAY (GL_LINEAR within a layer, CLAMP_TO_EDGE;
// layers are never filtered across, the shader mixes two of them). A stack
// with more layers than GL_MAX_ARRAY_TEXTURE_LAYERS is split into chunks that
// share their boundary layer, so every pair of neighbouring layers lies in one
// chunk and a plane between them is drawn from a single texture.
//
// Texels are in the data's own precision, with the same formats and value map
// as the 3D texture (render/volume_texture.h):
//   u8, i8 -> R8; u16, i16 -> R16 (signed types shifted to unsigned);
//   u32, i32, f32 -> R32F; data = texel * value_scale + value_offset.
#pragma once

#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <vector>

#include "lamina/gl/context.h"
#include "lamina/gl/resources.h"
#include "lamina/volume/volume.h"

namespace lamina {

// The two axes a layer of axis `axis` spans, in increasing order: its texel
// columns and rows (x -> (y, z), y -> (x, z), z -> (x, y)).
glm::ivec2 layer_axes(int axis);

// Layers [first, first + count) of one chunk.
struct LayerRange {
  int first = 0;
  int count = 0;
};

// How `layers` layers split into chunks of at most `max_layers` (>= 2) that
// overlap by one layer: chunk c starts at c * (max_layers - 1).
std::vector<LayerRange> stack_chunks(int layers, int max_layers);

struct StackChunk {
  Texture texture;   // GL_TEXTURE_2D_ARRAY
  LayerRange layers;
};

struct TextureStack {
  int axis = 2;
  glm::ivec2 layer_size{0};   // texels along layer_axes(axis)
  int layers = 0;             // the volume's samples along axis
  std::vector<StackChunk> chunks;
  double value_scale = 1;     // data = texel * value_scale + value_offset (scalar stacks)
  double value_offset = 0;
  int64_t bytes = 0;          // GL memory of all chunks

  // The chunk that holds layers l and l + 1 (l clamped to the stack).
  int chunk_of(int layer) const;
};

// Throws a GL error naming the volume when a layer exceeds GL_MAX_TEXTURE_SIZE
// or the upload fails (out of memory).
TextureStack upload_volume_stack(const Volume& volume, int axis, const Capabilities& caps);

// The central-difference gradients (volume/gradient.h, one per sample, x
// fastest) as an RGB32F stack along `axis`.
TextureStack upload_gradient_stack(const Volume& volume, const std::vector<glm::vec3>& gradients, int axis,
                                   const Capabilities& caps);

}  // namespace lamina
