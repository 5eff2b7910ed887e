#pragma once
// The window's ImGui panels around the views: the toolbar, the status line, the Open / Save As dialogs
// with their questions, and the offer to restore the last session's unsaved work.
#include "frontends/glfw/app.hpp"

namespace plushie::gui {

void draw_toolbar(App& a, int width);
void draw_status(App& a, int width, int height);

// Shows the Open or Save As dialog from the next frame, in the folder of the file name box.
void start_browse(App& a, App::Browse mode);
// The Open / Save As dialog and the two questions that may follow it.
void draw_dialogs(App& a);

// The recovery file's question at start (App::offer_recovery): restore that design, or discard it.
void draw_recovery(App& a);

}  // namespace plushie::gui
