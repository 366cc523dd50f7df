// The transfer table (render/transfer_texture.h) at table coordinate c:
// linearly filtered between entries, or, with TABLE_JUMPS (a transfer
// function that jumps: transfer/transfer_table.h, TableCell), linear on
// either side of the jump of the cell c falls in, so a step stays a step.
uniform sampler1D u_transfer;

#ifdef TABLE_JUMPS
uniform sampler2D u_table_cells;  // cell e in column e: row 0 r = its jump, rows 1-4 start, before, after, end
uniform float u_table_size;       // entries; there is one cell fewer

vec4 table_cell(int e, int row) { return texelFetch(u_table_cells, ivec2(e, row), 0); }

vec4 transfer_entry(float c) {
  // Entry e sits at coordinate (e + 0.5) / size.
  float u = clamp(c * u_table_size - 0.5, 0.0, u_table_size - 1.0);
  float e = min(floor(u), u_table_size - 2.0);
  float f = u - e;
  int cell = int(e);
  float j = table_cell(cell, 0).r;
  if (f < j || f <= 0.0) return mix(table_cell(cell, 1), table_cell(cell, 2), j > 0.0 ? f / j : 0.0);
  return mix(table_cell(cell, 3), table_cell(cell, 4), j < 1.0 ? (f - j) / (1.0 - j) : 1.0);
}
#else
vec4 transfer_entry(float c) { return texture(u_transfer, c); }
#endif
