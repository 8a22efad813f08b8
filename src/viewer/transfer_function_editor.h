#pragma once
// The transfer-function editor (Dear ImGui): control points over the log-scaled value histogram for 1D
// functions; widgets (or surfaces, materials) over the value x gradient-magnitude histogram for 2D ones.

#include <volren/core/transfer_function.h>
#include <volren/core/transfer_function_2d.h>

#include "histogram.h"

namespace volren::viewer {

class TransferFunctionEditor {
public:
    /// Draws the 1D editor; returns true when the user changed the function this frame.
    /// Left drag moves a point (kept between its neighbours), double-click adds one (colour interpolated),
    /// right-click deletes one (the last point stays).
    bool edit(TransferFunction1D& function, const Histograms& histograms);
    /// Draws the 2D editor; returns true on a change. Widgets: drag the body to move, the corner to resize,
    /// double-click to add, right-click to delete. Surfaces and materials: drag their value line.
    bool edit(TransferFunction2D& function, const Histograms& histograms);

private:
    int selected_ = -1;  ///< point, widget, surface or material under edit
    int dragging_ = -1;
    bool resizing_ = false;
};

}  // namespace volren::viewer
