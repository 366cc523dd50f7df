// The transfer-function editor: the volume's histogram (log scale) with the
// opacity curve and its points drawn over it, and the colour bar with its
// points below. Drag a point to move it; click where there is none to add
// one; right-click a point to remove it; the selected colour point's colour
// is edited with the picker under the bar. A categorical function's bar
// shows its labels, each a marker whose colour the picker edits (labels are
// the volume's values: they do not move); its opacity is edited per label
// value like any other.
#pragma once

#include <vector>

#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/histogram.h"

namespace lamina {

struct TfEditorState {
  int dragged_opacity = -1;   // index of the point under the mouse while a button is held
  int dragged_color = -1;
  int selected_color = -1;    // the colour point the picker edits

  bool dragging() const { return dragged_opacity >= 0 || dragged_color >= 0; }
};

struct TfEditorParams {
  float width = 340;                  // pixels
  float curve_height = 130;
  std::vector<double> boundaries;     // material boundaries to mark (auto classification)
};

// Draws the editor at ImGui's cursor and applies the mouse; returns true when
// `tf` changed. Points stay sorted by x, at least one of each kind remains.
bool edit_transfer_function(TransferFunction& tf, const Histogram& histogram, TfEditorState& state,
                            const TfEditorParams& params);

}  // namespace lamina
