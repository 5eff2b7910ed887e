#pragma once
// plushie-gui --replay: a recorded session fed to the window frame by frame, its screenshots, and the
// --save / --export when it has played.
#include <cstddef>
#include <string>

#include "frontends/designer/replay.hpp"
#include "frontends/glfw/app.hpp"
#include "frontends/glfw/args.hpp"

namespace plushie::gui {

struct ReplayDriver {
  designer::ReplayScript script;
  size_t step = 0;      // the next step to play
  int frames_left = 0;  // frames still to draw before the next step

  // Before the frame's input is handled: feeds recorded steps until one needs frames to pass, and closes
  // the window after the last. screenshot_now: the file this frame is to be saved as, if a step says so.
  // False when a step cannot be played (said on stderr).
  bool feed(App& a, std::string& screenshot_now);

  // After the last frame: says what was played, then --save and --export; the exit status.
  int finish(App& a, const Args& args) const;
};

// A replay's {"press": ...}: the mouse it queued for this frame goes to ImGui, after the backend has
// read the real mouse (between ImGui_ImplGlfw_NewFrame and ImGui::NewFrame).
void press_replayed_mouse(App& a);

// The back buffer as a PNG; false when it cannot be written (said on stderr).
bool write_screenshot(GLFWwindow* w, const std::string& path);

// The final frame, drawn once more into the back buffer (the surface of the newest shape, waited for)
// and written to path; false when it cannot be written (said on stderr).
bool write_final_screenshot(App& a, const std::string& path, int fb_w, int fb_h, double fb_scale);

}  // namespace plushie::gui
