#pragma once
// The 2D view beside the 3D one: the pattern's pieces (or, with P, the printable pages, where a piece
// is dragged to a manual position), and the movable split between the two views.
#include "frontends/glfw/app.hpp"

namespace plushie::gui {

// The 2D pattern view, drawn with ImGui's draw list: pieces side by side (left drag moves one), seam
// numbers on both sides, and the connector lines of Figure 8; the printable pages instead with P.
void draw_2d(App& a, const designer::Viewport& vp);

// The movable split between the 3D and 2D views: a thin handle on their border.
void draw_splitter(App& a, const designer::Viewport& view3d, int width);

}  // namespace plushie::gui
