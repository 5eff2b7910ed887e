#pragma once
// The GLFW window: an OpenGL 3.3 core context (multisampled unless the display renders in software) and
// Dear ImGui's GLFW and OpenGL 3 backends on it.
struct GLFWwindow;

namespace plushie::gui {

struct Args;

// After glfwInit: the window at args' size (not resizable while replaying), its context current;
// nullptr when it cannot be made (said on stderr).
GLFWwindow* create_window(const Args& args);

// ImGui's context and backends for the window (the callbacks are the App's: install_callbacks).
void init_imgui(GLFWwindow* window);
void shut_down_imgui();

}  // namespace plushie::gui
