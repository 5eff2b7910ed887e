#pragma once
// The 3D view: the display surface of the live or committed model with its seams, and what ImGui
// draws over it (the stroke being sketched, the empty canvas's hint, the help window).
#include "frontends/glfw/app.hpp"

namespace plushie::gui {

// sync: wait for the display surface of the newest shape (screenshots), else draw the newest one made.
void draw_3d(App& a, const designer::Viewport& vp, int fb_h, double fb_scale, bool sync = false);

// The stroke, the hint and the help window (F1) over the 3D view.
void draw_overlays(App& a, const designer::Viewport& vp);

}  // namespace plushie::gui
