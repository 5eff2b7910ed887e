// plushie-gui: the interactive designer (docs/ops/designer.md). The window is a thin shell: GLFW input
// becomes designer::InputEvents for the Controller, the Session runs operations on a worker thread, and
// each frame draws the live or committed model (OpenSubdiv-smoothed) beside its 2D pattern.
//
//   plushie-gui [DESIGN.json] [--replay EVENTS.json] [--screenshot OUT.png] [--save OUT.json]
//               [--export DIR] [--frame-stats OUT.json] [--size WxH] [--recovery FILE]
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <iostream>
#include <string>

#include "frontends/glfw/app.hpp"
#include "frontends/glfw/args.hpp"
#include "frontends/glfw/frame_stats.hpp"
#include "frontends/glfw/panels.hpp"
#include "frontends/glfw/replay_driver.hpp"
#include "frontends/glfw/thumbnails.hpp"
#include "frontends/glfw/view2d.hpp"
#include "frontends/glfw/view3d.hpp"
#include "frontends/glfw/window.hpp"

using namespace plushie::designer;
using namespace plushie::gui;

int main(int argc, char** argv) {
  Args args;
  ReplayDriver replay;
  try {
    if (!parse_args(argc, argv, args)) return 0;
    if (!args.replay.empty()) {
      replay.script = load_replay(args.replay);
      if (!args.size_given) args.width = replay.script.width, args.height = replay.script.height;
    }
  } catch (const std::exception& e) {
    std::cerr << "plushie-gui: " << e.what() << '\n' << kUsage;
    return 2;
  }
  glfwSetErrorCallback([](int, const char* what) { std::cerr << "plushie-gui: GLFW: " << what << '\n'; });
  if (!glfwInit()) {
    std::cerr << "plushie-gui: cannot open a window (no display? run it under xvfb-run for off-screen use)\n";
    return 1;
  }
  GLFWwindow* window = create_window(args);
  if (!window) {
    glfwTerminate();
    return 1;
  }
  int status = 0;
  {
    App a;
    Thumbnails thumbnails;  // its GL objects go before the context does
    a.window = window;
    a.replaying = !args.replay.empty();
    a.hand = glfwCreateStandardCursor(GLFW_HAND_CURSOR);
    init_imgui(window);
    install_callbacks(a);
    std::string gl_error;
    if (!a.renderer.init(gl_error)) {
      std::cerr << "plushie-gui: " << gl_error << '\n';
      status = 1;
    }
    if (status == 0) status = start_document(a, args);
    while (status == 0 && !glfwWindowShouldClose(window)) {
      const auto t0 = Clock::now();
      // With no operation running, no surface being refined and no input for a few frames, every frame
      // would be the last one again: wait for input instead (at most half a second, for anything timed).
      // A software renderer otherwise keeps both cores busy drawing an unchanged window.
      if (calm(a)) glfwWaitEventsTimeout(0.5);
      else glfwPollEvents();
      const uint64_t uploaded_before = a.uploaded_serial;
      ++a.calm_frames;
      if (!a.events.empty()) a.calm_frames = 0;
      int ww, wh, fw, fh;
      glfwGetWindowSize(window, &ww, &wh);
      glfwGetFramebufferSize(window, &fw, &fh);
      const double fb_scale = ww > 0 ? double(fw) / ww : 1.0;
      const int split_x = int(a.split * ww);
      a.ctl.view3d = layout_view3d(ww, wh, a.split);
      const Viewport view2d{split_x, kToolbarHeight, std::max(1, ww - split_x), a.ctl.view3d.height};
      std::string screenshot_now;
      if (a.replaying && !replay.feed(a, screenshot_now)) status = 1;
      update_state(a);
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      press_replayed_mouse(a);
      ImGui::NewFrame();
      draw_toolbar(a, ww);
      draw_2d(a, view2d);
      draw_splitter(a, a.ctl.view3d, ww);
      draw_status(a, ww, wh);
      draw_overlays(a, a.ctl.view3d);
      thumbnails.overlay(a);
      draw_recovery(a);
      draw_dialogs(a);
      ImGui::Render();
      a.buttons.swap(a.buttons_drawn);
      a.buttons_drawn.clear();
      glViewport(0, 0, fw, fh);
      glClearColor(0.9f, 0.9f, 0.9f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      a.gl_start_ms = ms_since(t0);
      a.refine_ms = 0.0;
      draw_3d(a, a.ctl.view3d, fh, fb_scale, !screenshot_now.empty());
      thumbnails.render(a, fb_scale, !screenshot_now.empty());
      if (a.uploaded_serial != uploaded_before) a.calm_frames = 0;
      a.logic_ms.push_back(a.gl_start_ms + a.refine_ms);
      glViewport(0, 0, fw, fh);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      if (!screenshot_now.empty() && !write_screenshot(window, screenshot_now)) status = 1;
      // The window thread's own work ends here; the swap waits for the rasterizer (a GPU, or Mesa's
      // llvmpipe threads under Xvfb) and the X server.
      a.work_ms.push_back(ms_since(t0));
      glfwSwapBuffers(window);
      a.frame_ms.push_back(ms_since(t0));
      a.frame_busy.push_back(a.session.busy());
      a.frame_pulling.push_back(a.ctl.pulling());
      if (a.replaying && glfwWindowShouldClose(window) && !args.screenshot.empty() &&
          !write_final_screenshot(a, args.screenshot, fw, fh, fb_scale))
        status = 1;
    }
    if (status == 0 && a.replaying) status = replay.finish(a, args);
    if (!args.frame_stats.empty()) write_frame_stats(a, args.frame_stats, a.drawn_vertices);
    // A clean exit with everything saved leaves nothing to recover; unsaved work stays in the recovery
    // file and is offered at the next start.
    if (status == 0 && !a.replaying && !a.doc.dirty) clear_recovery(a.recovery);
    for (const auto& [path, tex] : a.textures) a.renderer.delete_texture(tex);
    shut_down_imgui();
    glfwDestroyCursor(a.hand);
    remove_callbacks(a);
  }
  glfwDestroyWindow(window);
  glfwTerminate();
  return status;
}
