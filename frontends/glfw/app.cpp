// The App's helpers and the GLFW input callbacks: GLFW input becomes designer::InputEvents for the
// Controller; textures, piece shapes and face colours are made here once and kept on the App.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <stb_image.h>

#include "frontends/glfw/app.hpp"

#include <iostream>

namespace plushie::gui {

using namespace designer;

// Patch colours (the paper's pastel cloth).
const float kPalette[][3] = {{0.95f, 0.72f, 0.55f}, {0.62f, 0.78f, 0.95f}, {0.70f, 0.90f, 0.62f}, {0.96f, 0.86f, 0.50f},
                             {0.85f, 0.68f, 0.93f}, {0.95f, 0.62f, 0.70f}, {0.60f, 0.88f, 0.86f}};

static App& app_of(GLFWwindow* w) { return *static_cast<App*>(glfwGetWindowUserPointer(w)); }

static int mods_of(int glfw_mods) {
  return ((glfw_mods & GLFW_MOD_SHIFT) ? kModShift : 0) | ((glfw_mods & GLFW_MOD_CONTROL) ? kModCtrl : 0);
}

static void on_mouse_button(GLFWwindow* w, int button, int action, int mods) {
  App& a = app_of(w);
  a.calm_frames = 0;
  ImGui_ImplGlfw_MouseButtonCallback(w, button, action, mods);
  if (a.replaying) return;
  double x, y;
  glfwGetCursorPos(w, &x, &y);
  InputEvent e;
  e.type = action == GLFW_PRESS ? InputEvent::Type::Down : InputEvent::Type::Up;
  e.pos = {x, y};
  e.button = button == GLFW_MOUSE_BUTTON_RIGHT ? MouseButton::Right
             : button == GLFW_MOUSE_BUTTON_MIDDLE ? MouseButton::Middle : MouseButton::Left;
  e.mods = mods_of(mods);
  if (e.type == InputEvent::Type::Down && ImGui::GetIO().WantCaptureMouse) return;
  a.events.push_back(e);
}

static void on_cursor(GLFWwindow* w, double x, double y) {
  App& a = app_of(w);
  a.calm_frames = 0;
  if (a.replaying) return;
  InputEvent e;
  e.type = InputEvent::Type::Move;
  e.pos = {x, y};
  a.events.push_back(e);
}

static void on_scroll(GLFWwindow* w, double dx, double dy) {
  App& a = app_of(w);
  a.calm_frames = 0;
  ImGui_ImplGlfw_ScrollCallback(w, dx, dy);
  if (a.replaying || ImGui::GetIO().WantCaptureMouse) return;
  double x, y;
  glfwGetCursorPos(w, &x, &y);
  InputEvent e;
  e.type = InputEvent::Type::Scroll;
  e.pos = {x, y};
  e.scroll = dy;
  a.events.push_back(e);
}

static void on_key(GLFWwindow* w, int key, int scancode, int action, int mods) {
  App& a = app_of(w);
  a.calm_frames = 0;
  ImGui_ImplGlfw_KeyCallback(w, key, scancode, action, mods);
  if (a.replaying || action != GLFW_PRESS || ImGui::GetIO().WantCaptureKeyboard) return;
  InputEvent e;
  e.type = InputEvent::Type::Key;
  e.key = key;  // GLFW's printable key codes are the upper-case ASCII codes, as designer's are
  e.mods = mods_of(mods);
  a.events.push_back(e);
}

void install_callbacks(App& a) {
  glfwSetWindowUserPointer(a.window, &a);
  glfwSetMouseButtonCallback(a.window, on_mouse_button);
  glfwSetCursorPosCallback(a.window, on_cursor);
  glfwSetScrollCallback(a.window, on_scroll);
  glfwSetKeyCallback(a.window, on_key);
  glfwSetCharCallback(a.window, [](GLFWwindow* w, unsigned c) {
    app_of(w).calm_frames = 0;
    ImGui_ImplGlfw_CharCallback(w, c);
  });
  // A resized or uncovered window is drawn anew (and ImGui's layout settles over a few frames).
  glfwSetFramebufferSizeCallback(a.window, [](GLFWwindow* w, int, int) { app_of(w).calm_frames = 0; });
  glfwSetWindowRefreshCallback(a.window, [](GLFWwindow* w) { app_of(w).calm_frames = 0; });
}

void remove_callbacks(App& a) { glfwSetWindowUserPointer(a.window, nullptr); }

int start_document(App& a, const Args& args) {
  if (args.edge_length > 0) a.doc.set_edge_length(args.edge_length);
  a.recovery = args.recovery.empty() ? default_recovery_path() : std::filesystem::path(args.recovery);
  if (!a.replaying && std::filesystem::exists(a.recovery)) a.offer_recovery = true;
  if (!args.design.empty()) {
    try {
      a.doc.replace(open_design(args.design, a.registry, {}));
      a.doc.path = args.design;
      a.save_box = args.design;
      a.framed = false;
    } catch (const std::exception& e) {
      std::cerr << "plushie-gui: " << e.what() << '\n';
      return 2;
    }
  }
  return 0;
}

bool calm(const App& a) {
  const auto shown_surface = a.surfaces.latest();
  const bool refining = a.request_serial > 0 && (!shown_surface || shown_surface->serial < a.request_serial);
  return !a.replaying && !a.session.busy() && !refining && a.calm_frames >= 3 && !ImGui::IsAnyItemActive() &&
         !ImGui::IsAnyMouseDown();
}

void update_state(App& a) {
  bool moved = false;
  Eigen::Vector2d cursor;
  while (!a.events.empty()) {
    const InputEvent e = a.events.front();
    a.events.pop_front();
    if (e.type == InputEvent::Type::Move) moved = true, cursor = e.pos;
    a.ctl.handle(e);
  }
  for (const auto& line : a.session.poll()) a.ctl.set_status(line);
  if (a.doc.revision() != a.seen_revision) {
    a.seen_revision = a.doc.revision();
    a.calm_frames = 0;
    if (!a.replaying) {
      try {
        write_recovery(a.doc, a.recovery);
      } catch (const std::exception& e) {
        a.ctl.set_status(std::string("autosave failed: ") + e.what());
      }
    }
    // A model drawn here stays where it was drawn; an opened one is brought into view.
    if (!a.framed && !a.doc.empty()) a.camera.frame(a.doc.model(), a.ctl.view3d);
    a.framed = true;
    a.piece_offset.clear();
    a.dragging_piece = a.drag_page = a.drag_item = -1;  // what was being dragged may be gone
    if (a.selected_piece >= int(a.doc.model().pattern.patches.size())) a.selected_piece = -1;
  }
  if (moved && !a.replaying) {
    const bool on = a.ctl.over_seam(cursor);
    if (on != a.hand_on) glfwSetCursor(a.window, on ? a.hand : nullptr), a.hand_on = on;
  }
}

bool button(App& a, const std::string& window, const char* label) {
  const bool pressed = ImGui::Button(label);
  a.buttons_drawn[window + "/" + label] = {ImGui::GetItemRectMin(), ImGui::GetItemRectMax()};
  return pressed;
}

const float* patch_colour(size_t patch_index) { return kPalette[patch_index % (sizeof kPalette / sizeof kPalette[0])]; }

std::vector<float> face_colors(const Model& m, int32_t faces) {
  // RGBA: a buffer texture of three-channel texels needs GL 4.0.
  std::vector<float> rgb;
  rgb.reserve(4 * static_cast<size_t>(faces));
  for (size_t pi = 0; pi < m.pattern.patches.size(); ++pi) {
    const float* c = patch_colour(pi);
    const int32_t n = m.pattern.patches[pi].num_triangles();
    for (int32_t t = 0; t < n; ++t) rgb.insert(rgb.end(), {c[0], c[1], c[2], 1.0f});
  }
  rgb.resize(4 * static_cast<size_t>(faces), 0.8f);
  return rgb;
}

// The GL texture of an image file, loaded once (stb_image); 0 when it cannot be read, said once.
static unsigned texture_for(App& a, const std::string& path) {
  auto it = a.textures.find(path);
  if (it != a.textures.end()) return it->second;
  int w = 0, h = 0, n = 0;
  // The size first, so a huge image is refused before it is decoded.
  const bool readable = stbi_info(path.c_str(), &w, &h, &n) != 0;
  unsigned char* px = readable && w <= 8192 && h <= 8192 ? stbi_load(path.c_str(), &w, &h, &n, 4) : nullptr;
  unsigned tex = 0;
  if (readable && (w > 8192 || h > 8192)) {
    a.ctl.set_status("texture: " + path + " is larger than 8192 x 8192 pixels");
  } else if (!px) {
    a.ctl.set_status("texture: cannot read " + path + " (" + (stbi_failure_reason() ? stbi_failure_reason() : "?") + ")");
  } else {
    tex = a.renderer.make_texture(px, w, h);
  }
  if (px) stbi_image_free(px);
  a.textures[path] = tex;
  return tex;
}

unsigned texture_of(App& a, int32_t patch_id) {
  const auto& images = a.doc.state().design.textures;
  const auto it = images.find(patch_id);
  return it == images.end() ? 0 : texture_for(a, it->second);
}

const std::vector<designer::PieceShape>& piece_shapes(App& a) {
  const auto& patches = a.doc.model().pattern.patches;
  if (a.shapes_revision != a.doc.revision() || a.piece_shapes.size() != patches.size()) {
    a.piece_shapes.clear();
    for (const Patch& p : patches) a.piece_shapes.push_back(designer::piece_shape(p));
    a.shapes_revision = a.doc.revision();
  }
  return a.piece_shapes;
}

}  // namespace plushie::gui
