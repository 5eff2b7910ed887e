// Creating the window: the context hints, the multisampling choice (a hidden probe window asks which
// renderer the display has), and ImGui's setup and teardown.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include "frontends/glfw/window.hpp"

#include <iostream>
#include <string>

#include "frontends/glfw/args.hpp"

namespace plushie::gui {

GLFWwindow* create_window(const Args& args) {
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_RESIZABLE, args.replay.empty() ? GLFW_TRUE : GLFW_FALSE);
  int samples = args.samples;
  if (samples < 0) {
    // A software renderer (Mesa's llvmpipe under Xvfb, on a machine without a GPU) rasterizes on the
    // cores the solver needs, and 4x multisampling there almost doubles the frame (docs/performance.md):
    // a hidden probe window asks which renderer this display has.
    samples = 4;
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    if (GLFWwindow* probe = glfwCreateWindow(16, 16, "probe", nullptr, nullptr)) {
      glfwMakeContextCurrent(probe);
      const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
      const std::string name = renderer ? renderer : "";
      if (name.find("llvmpipe") != std::string::npos || name.find("softpipe") != std::string::npos ||
          name.find("Software") != std::string::npos || name.find("SWR") != std::string::npos)
        samples = 0;
      glfwMakeContextCurrent(nullptr);
      glfwDestroyWindow(probe);
    }
    glfwWindowHint(GLFW_VISIBLE, GLFW_TRUE);
  }
  glfwWindowHint(GLFW_SAMPLES, samples);
  GLFWwindow* window = glfwCreateWindow(args.width, args.height, "Plushie", nullptr, nullptr);
  if (!window) {
    std::cerr << "plushie-gui: cannot create an OpenGL 3.3 window\n";
    return nullptr;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(args.replay.empty() ? 1 : 0);
  return window;
}

void init_imgui(GLFWwindow* window) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsLight();
  ImGui_ImplGlfw_InitForOpenGL(window, false);
  ImGui_ImplOpenGL3_Init("#version 330");
}

void shut_down_imgui() {
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
}

}  // namespace plushie::gui
