// Playing a recorded session in the window: input steps are queued as if GLFW had sent them, presses go
// through ImGui's own input, screenshots read the back buffer; --save and --export follow the last step.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_opengl3.h>
#include <stb_image_write.h>

#include "frontends/glfw/replay_driver.hpp"

#include <cstring>
#include <iostream>
#include <vector>

#include "engine/io/export.hpp"
#include "engine/print/print.hpp"
#include "frontends/glfw/panels.hpp"
#include "frontends/glfw/view3d.hpp"

namespace plushie::gui {

using namespace designer;

bool ReplayDriver::feed(App& a, std::string& screenshot_now) {
  bool ok = true;
  // Feed recorded steps until one needs frames to pass.
  while (frames_left == 0 && step < script.steps.size()) {
    const ReplayStep& st = script.steps[step];
    if (st.kind == ReplayStep::Kind::Input) a.events.push_back(st.event);
    else if (st.kind == ReplayStep::Kind::Wait) {
      // Keep drawing the inflation until it is done (and let queued input reach the controller).
      if (!a.events.empty() || a.session.busy()) break;
    } else if (st.kind == ReplayStep::Kind::Frames) frames_left = st.frames;
    else if (st.kind == ReplayStep::Kind::Texture) a.ctl.set_texture(static_cast<size_t>(st.piece), st.path);
    else if (st.kind == ReplayStep::Kind::Dialog) {
      start_browse(a, st.path == "open" ? App::Browse::Open : App::Browse::SaveAs);
      if (!st.folder.empty() && !a.browser.open(st.folder)) a.ctl.set_status(a.browser.error());
    }
    else if (st.kind == ReplayStep::Kind::Press) {
      // The button where the last frame drew it: the mouse over it, pressed, released (a frame each).
      const auto it = a.buttons.find(st.path);
      if (it == a.buttons.end()) {
        std::string drawn;
        for (const auto& [name, rect] : a.buttons) drawn += (drawn.empty() ? "" : ", ") + name;
        std::cerr << "plushie-gui: replay event " << step << ": no button \"" << st.path
                  << "\" on the screen (there are: " << drawn << ")\n";
        ok = false;
        break;
      }
      const ImVec2 at((it->second.first.x + it->second.second.x) / 2, (it->second.first.y + it->second.second.y) / 2);
      a.ui_mouse = {{at, false}, {at, true}, {at, false}};
      frames_left = 3;
    }
    else if (st.kind == ReplayStep::Kind::Screenshot) {
      screenshot_now = st.path;
      ++step;
      break;
    }
    ++step;
  }
  if (frames_left > 0) --frames_left;
  if (step >= script.steps.size() && frames_left == 0 && a.events.empty() && !a.session.busy() &&
      screenshot_now.empty()) {
    glfwSetWindowShouldClose(a.window, GLFW_TRUE);
  }
  return ok;
}

int ReplayDriver::finish(App& a, const Args& args) const {
  int status = 0;
  std::cerr << "plushie-gui: replayed " << script.steps.size() << " steps in " << a.frame_ms.size() << " frames; "
            << a.ctl.status() << '\n';
  if (!args.save.empty() && !a.ctl.save(args.save)) {
    std::cerr << "plushie-gui: " << a.ctl.status() << '\n';
    status = 2;
  }
  if (!args.export_dir.empty() && status == 0) {
    try {
      const auto job = print::make_print_job(a.doc.model(), print::PrintOptions{}, "design");
      write_outputs(args.export_dir, a.doc.model(), a.doc.state().reports, print::printable_files(job));
    } catch (const std::exception& e) {
      std::cerr << "plushie-gui: export: " << e.what() << '\n';
      status = 1;
    }
  }
  return status;
}

void press_replayed_mouse(App& a) {
  if (a.ui_mouse.empty()) return;
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = a.ui_mouse.front().pos;
  io.MouseDown[0] = a.ui_mouse.front().down;
  a.ui_mouse.pop_front();
}

bool write_screenshot(GLFWwindow* w, const std::string& path) {
  int fw, fh;
  glfwGetFramebufferSize(w, &fw, &fh);
  std::vector<unsigned char> px(static_cast<size_t>(fw) * fh * 4), flipped(px.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, fw, fh, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  for (int y = 0; y < fh; ++y)
    std::memcpy(&flipped[static_cast<size_t>(y) * fw * 4], &px[static_cast<size_t>(fh - 1 - y) * fw * 4], static_cast<size_t>(fw) * 4);
  if (stbi_write_png(path.c_str(), fw, fh, 4, flipped.data(), fw * 4)) return true;
  std::cerr << "plushie-gui: cannot write " << path << '\n';
  return false;
}

bool write_final_screenshot(App& a, const std::string& path, int fb_w, int fb_h, double fb_scale) {
  glViewport(0, 0, fb_w, fb_h);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  draw_3d(a, a.ctl.view3d, fb_h, fb_scale, true);
  glViewport(0, 0, fb_w, fb_h);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  return write_screenshot(a.window, path);
}

}  // namespace plushie::gui
