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
#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <numeric>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/io/export.hpp"
#include "engine/print/print.hpp"
#include "frontends/designer/controller.hpp"
#include "frontends/designer/file_browser.hpp"
#include "frontends/designer/pages.hpp"
#include "frontends/designer/piece_fill.hpp"
#include "frontends/designer/replay.hpp"
#include "frontends/glfw/renderer.hpp"
#include "frontends/glfw/subdivision.hpp"
#include "ops/registry.hpp"

using namespace plushie;
using namespace plushie::designer;
using Clock = std::chrono::steady_clock;

namespace {

struct Args {
  std::string design, replay, screenshot, save, export_dir, frame_stats, recovery;
  double edge_length = 0.0;
  int samples = -1;  // multisampling: -1 chooses (4, none on a software renderer)
  int width = 1280, height = 720;
  bool size_given = false;
};

const char* kUsage =
    "usage: plushie-gui [DESIGN.json] [--replay EVENTS.json] [--screenshot OUT.png] [--save OUT.json]\n"
    "                   [--export DIR] [--frame-stats OUT.json] [--size WxH] [--recovery FILE]\n"
    "                   [--edge-length CM] [--samples N]\n";

// The help overlay; a gesture whose operation has not landed says so.
std::string help_text(const OperationRegistry& registry) {
  auto state = [&](GestureKind k) { return gesture_available(k, registry) ? "" : " (not available yet)"; };
  return std::string("Sketch in the 3D view (left):\n") +
         "  closed stroke on the empty canvas   create a model" + state(GestureKind::Create) + "\n" +
         "  stroke across the model             cut" + state(GestureKind::Cut) + "\n" +
         "  stroke from the model to the model  add a part" + state(GestureKind::Part) + "\n" +
         "  drag near a seam, off the model     pull the seam" + state(GestureKind::Pull) + "\n" +
         "Mouse: right drag orbit, middle or shift+right drag pan, wheel zoom\n"
         "2D pattern view (right): left drag moves a piece, right drag pans, wheel zooms\n"
         "Keys: Ctrl+Z undo, Ctrl+Shift+Z redo, Ctrl+S save, Esc cancel,\n"
         "      0-3 subdivision level, C connector lines, P printable pages in the 2D view,\n"
         "      F frame the model, F1 or H this help";
}

// Patch colours (the paper's pastel cloth).
const float kPalette[][3] = {{0.95f, 0.72f, 0.55f}, {0.62f, 0.78f, 0.95f}, {0.70f, 0.90f, 0.62f}, {0.96f, 0.86f, 0.50f},
                             {0.85f, 0.68f, 0.93f}, {0.95f, 0.62f, 0.70f}, {0.60f, 0.88f, 0.86f}};

struct App {
  GLFWwindow* window = nullptr;
  OperationRegistry registry = ops::default_registry();
  Document doc;
  Camera camera;
  Session session{doc, registry};
  Controller ctl{doc, session, camera, registry};
  gui::Renderer renderer;
  gui::SurfaceWorker surfaces;  // refines the display surface off the window thread
  uint64_t requested_key = ~0ull, request_serial = 0, uploaded_serial = 0;
  int shown_level = 0;
  size_t shown_triangles = 0;
  std::shared_ptr<const SimMesh> doc_mesh;  // the document's mesh, shared with the surface worker
  std::deque<InputEvent> events;
  double split = 0.62;  // 3D view's share of the width
  // 2D view
  Eigen::Vector2d view2d_center{0, 0};
  double view2d_scale = 8.0;  // px per cm
  std::vector<Eigen::Vector2d> piece_offset;  // per patch index
  std::vector<designer::PieceShape> piece_shapes;  // per patch index, of the document's revision below
  uint64_t shapes_revision = ~0ull;
  uint64_t laid_out_revision = ~0ull;
  int dragging_piece = -1;
  uint64_t seen_revision = 0;
  bool framed = true;  // false: bring the model into view at the next change (after open)
  std::string save_box = "design.json";
  std::filesystem::path recovery;
  bool offer_recovery = false;
  bool replaying = false;
  std::vector<double> frame_ms;
  std::vector<bool> frame_busy;
  std::vector<double> work_ms;  // per frame: the window thread's work before the buffer swap
  std::vector<double> logic_ms;  // per frame: input, session, ImGui, the surface request (no GL calls)
  double refine_ms = 0.0, gl_start_ms = 0.0;
  int drawn_vertices = 0;  // largest cloth mesh drawn (frame statistics)
  std::shared_ptr<const gui::SurfaceUV> uv;  // the document pattern's (u, v), face-varying
  uint64_t uv_revision = ~0ull;
  std::map<std::string, unsigned> textures;  // image path -> GL texture (0: could not be read)
  int selected_piece = -1;
  std::optional<print::PrintJob> print_job;  // the printable layout shown with P
  uint64_t print_revision = ~0ull;
  bool pages_fitted = false, showing_pages = false;
  // A piece being dragged on the pages: its page and placement, and how far it has moved (page cm).
  int drag_page = -1, drag_item = -1;
  Eigen::Vector2d drag_delta{0, 0};
  std::string texture_box;
  // The Open and Save As dialogs: the folder listing, which dialog is up, its file name box; a design
  // waiting for the user to agree to drop unsaved changes, a file waiting to be replaced by a save.
  FileBrowser browser;
  enum class Browse { None, Open, SaveAs } browse = Browse::None;
  bool browse_started = false;
  std::string browse_name;
  std::filesystem::path pending_open, pending_save;
  GLFWcursor* hand = nullptr;
  bool hand_on = false;
  int calm_frames = 0;  // frames drawn since the last input, document change or surface upload
  // The buttons of the last frame and of the one being drawn, by "window/label", where they are: a
  // replay's {"press": ...} clicks one through ImGui's own input, as the mouse would.
  std::map<std::string, std::pair<ImVec2, ImVec2>> buttons, buttons_drawn;
  struct UiMouse {
    ImVec2 pos;
    bool down;
  };
  std::deque<UiMouse> ui_mouse;  // one per frame: hover, press, release
};

App* g_app = nullptr;

// ImGui::Button, with where it is drawn remembered for replays.
bool button(App& a, const std::string& window, const char* label) {
  const bool pressed = ImGui::Button(label);
  a.buttons_drawn[window + "/" + label] = {ImGui::GetItemRectMin(), ImGui::GetItemRectMax()};
  return pressed;
}

int mods_of(int glfw_mods) {
  return ((glfw_mods & GLFW_MOD_SHIFT) ? kModShift : 0) | ((glfw_mods & GLFW_MOD_CONTROL) ? kModCtrl : 0);
}

void on_mouse_button(GLFWwindow* w, int button, int action, int mods) {
  g_app->calm_frames = 0;
  ImGui_ImplGlfw_MouseButtonCallback(w, button, action, mods);
  if (g_app->replaying) return;
  double x, y;
  glfwGetCursorPos(w, &x, &y);
  InputEvent e;
  e.type = action == GLFW_PRESS ? InputEvent::Type::Down : InputEvent::Type::Up;
  e.pos = {x, y};
  e.button = button == GLFW_MOUSE_BUTTON_RIGHT ? MouseButton::Right
             : button == GLFW_MOUSE_BUTTON_MIDDLE ? MouseButton::Middle : MouseButton::Left;
  e.mods = mods_of(mods);
  if (e.type == InputEvent::Type::Down && ImGui::GetIO().WantCaptureMouse) return;
  g_app->events.push_back(e);
}

void on_cursor(GLFWwindow* w, double x, double y) {
  g_app->calm_frames = 0;
  if (g_app->replaying) return;
  InputEvent e;
  e.type = InputEvent::Type::Move;
  e.pos = {x, y};
  g_app->events.push_back(e);
}

void on_scroll(GLFWwindow* w, double dx, double dy) {
  g_app->calm_frames = 0;
  ImGui_ImplGlfw_ScrollCallback(w, dx, dy);
  if (g_app->replaying || ImGui::GetIO().WantCaptureMouse) return;
  double x, y;
  glfwGetCursorPos(w, &x, &y);
  InputEvent e;
  e.type = InputEvent::Type::Scroll;
  e.pos = {x, y};
  e.scroll = dy;
  g_app->events.push_back(e);
}

void on_key(GLFWwindow* w, int key, int scancode, int action, int mods) {
  g_app->calm_frames = 0;
  ImGui_ImplGlfw_KeyCallback(w, key, scancode, action, mods);
  if (g_app->replaying || action != GLFW_PRESS || ImGui::GetIO().WantCaptureKeyboard) return;
  InputEvent e;
  e.type = InputEvent::Type::Key;
  e.key = key;  // GLFW's printable key codes are the upper-case ASCII codes, as designer's are
  e.mods = mods_of(mods);
  g_app->events.push_back(e);
}

std::vector<float> face_colors(const Model& m, int32_t faces) {
  // RGBA: a buffer texture of three-channel texels needs GL 4.0.
  std::vector<float> rgb;
  rgb.reserve(4 * static_cast<size_t>(faces));
  for (size_t pi = 0; pi < m.pattern.patches.size(); ++pi) {
    const float* c = kPalette[pi % (sizeof kPalette / sizeof kPalette[0])];
    const int32_t n = m.pattern.patches[pi].num_triangles();
    for (int32_t t = 0; t < n; ++t) rgb.insert(rgb.end(), {c[0], c[1], c[2], 1.0f});
  }
  rgb.resize(4 * static_cast<size_t>(faces), 0.8f);
  return rgb;
}

// The GL texture of an image file, loaded once (stb_image); 0 when it cannot be read, said once.
unsigned texture_for(App& a, const std::string& path) {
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

// The GL texture the document gives a piece (by patch id), 0 for its plain colour.
unsigned texture_of(App& a, int32_t patch_id) {
  const auto& images = a.doc.state().design.textures;
  const auto it = images.find(patch_id);
  return it == images.end() ? 0 : texture_for(a, it->second);
}

// The document's pieces as the views draw them (outline, coarse fill, (u, v) box), made once per revision.
const std::vector<designer::PieceShape>& piece_shapes(App& a) {
  const auto& patches = a.doc.model().pattern.patches;
  if (a.shapes_revision != a.doc.revision() || a.piece_shapes.size() != patches.size()) {
    a.piece_shapes.clear();
    for (const Patch& p : patches) a.piece_shapes.push_back(designer::piece_shape(p));
    a.shapes_revision = a.doc.revision();
  }
  return a.piece_shapes;
}

// sync: wait for the display surface of the newest shape (screenshots), else draw the newest one made.
void draw_3d(App& a, const Viewport& vp, int fb_h, double fb_scale, bool sync = false) {
  auto live = a.session.live();
  const Model& doc_model = a.doc.model();
  const SimMesh& mesh = live ? live->mesh : doc_model.mesh;
  a.drawn_vertices = std::max(a.drawn_vertices, mesh.num_vertices());
  glViewport(int(vp.x * fb_scale), int(fb_h - (vp.y + vp.height) * fb_scale), int(vp.width * fb_scale),
             int(vp.height * fb_scale));
  glEnable(GL_SCISSOR_TEST);
  glScissor(int(vp.x * fb_scale), int(fb_h - (vp.y + vp.height) * fb_scale), int(vp.width * fb_scale),
            int(vp.height * fb_scale));
  glClearColor(0.97f, 0.96f, 0.93f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
  // A new shape (or level) goes to the surface worker; the window draws the newest arrays it has made,
  // so refining never costs a frame.
  const uint64_t key = (live ? live->serial : 0) * 1000003ull + a.doc.revision() * 31ull + uint64_t(a.ctl.subdivision);
  const bool new_topology = live && (live->mesh.num_faces() != doc_model.mesh.num_faces() ||
                                     live->mesh.num_vertices() != doc_model.mesh.num_vertices());
  if (a.uv_revision != a.doc.revision()) {
    // Face-varying (u, v): every pattern vertex of every patch is a value; faces are in patch order.
    auto uv = std::make_shared<gui::SurfaceUV>();
    int base = 0;
    for (const Patch& p : doc_model.pattern.patches) {
      const auto all = p.all_uv();
      for (const auto& q : all) uv->values.insert(uv->values.end(), {float(q.x()), float(q.y())});
      for (const auto& t : p.triangles()) uv->corners.insert(uv->corners.end(), {base + t[0], base + t[1], base + t[2]});
      base += static_cast<int>(all.size());
    }
    a.uv = std::move(uv);
    a.doc_mesh = std::make_shared<SimMesh>(doc_model.mesh);
    a.uv_revision = a.doc.revision();
  }
  if (key != a.requested_key && mesh.num_faces() > 0) {
    const auto t0 = Clock::now();
    gui::SurfaceRequest r;
    r.mesh = live ? std::shared_ptr<const SimMesh>(live, &live->mesh) : a.doc_mesh;
    r.origin = live ? live->origin : doc_model.origin;
    r.level = a.ctl.subdivision;
    // The live shape of a new model has no pattern yet: one colour, no seams, no textures.
    r.doc_revision = new_topology ? ~0ull : a.doc.revision();
    if (new_topology) {
      r.face_rgb.resize(4 * static_cast<size_t>(mesh.num_faces()));
      for (size_t i = 0; i < r.face_rgb.size(); i += 4)
        r.face_rgb[i] = 0.95f, r.face_rgb[i + 1] = 0.72f, r.face_rgb[i + 2] = 0.55f, r.face_rgb[i + 3] = 1.0f;
    } else {
      r.uv = a.uv;
      r.face_rgb = face_colors(doc_model, mesh.num_faces());
      for (const Seam& seam : doc_model.pattern.seams) {
        const Patch& p = doc_model.pattern.patch(seam.sides[0].patch);
        std::vector<int32_t> chain;
        for (int32_t i : seam.sides[0].vertices) chain.push_back(p.vertex3d(i));
        r.seams.push_back(std::move(chain));
      }
    }
    a.request_serial = a.surfaces.request(std::move(r));
    a.requested_key = key;
    a.refine_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }
  if (mesh.num_faces() == 0) return;
  if (sync) a.surfaces.wait(a.request_serial);
  const auto shown = a.surfaces.latest();
  if (!shown) return;
  const bool upload = shown->serial != a.uploaded_serial;
  a.uploaded_serial = shown->serial;
  a.shown_level = shown->level;
  a.shown_triangles = shown->triangles.size() / 3;
  const Eigen::Matrix4f clip = a.camera.clip_matrix(vp);
  const Eigen::Matrix3f view_t = a.camera.view.basis().transpose().cast<float>();
  std::vector<gui::TexturedRange> textured;
  if (shown->doc_revision == a.doc.revision() && !shown->uvs.empty()) {
    uint32_t first = 0;
    const uint32_t scale = 1u << (2 * shown->level);
    const auto& patches = doc_model.pattern.patches;
    for (size_t pi = 0; pi < patches.size(); ++pi) {
      const Patch& p = patches[pi];
      const uint32_t count = static_cast<uint32_t>(p.num_triangles()) * scale;
      const unsigned tex = texture_of(a, p.id);
      if (tex) {
        gui::TexturedRange r;
        r.first_face = first;
        r.face_count = count;
        r.texture = tex;
        const Eigen::AlignedBox2d& box = piece_shapes(a)[pi].box;
        r.uv_min[0] = float(box.min().x());
        r.uv_min[1] = float(box.min().y());
        r.uv_size[0] = float(std::max(box.sizes().x(), 1e-6));
        r.uv_size[1] = float(std::max(box.sizes().y(), 1e-6));
        textured.push_back(r);
      }
      first += count;
    }
  }
  a.renderer.draw_surface(*shown, clip, view_t, upload, textured);
  glLineWidth(2.0f);
  a.renderer.draw_lines(shown->seam_xyz, {0.35f, 0.22f, 0.15f}, clip);
}

// Pages mode: which page a view point is on, in page cm (y down).
std::pair<int, Eigen::Vector2d> page_point(const App& a, const Viewport& vp, ImVec2 px) {
  const double W = a.print_job->layout.format.width, gap = 2.0;
  const Eigen::Vector2d q(a.view2d_center.x() + (px.x - vp.x - 0.5 * vp.width) / a.view2d_scale,
                          a.view2d_center.y() + (px.y - vp.y - 0.5 * vp.height) / a.view2d_scale);
  const int page = static_cast<int>(std::floor(q.x() / (W + gap)));
  return {page, Eigen::Vector2d(q.x() - page * (W + gap), q.y())};
}

void pick_placement(App& a, const Viewport& vp, ImVec2 px) {
  a.drag_page = a.drag_item = -1;
  if (!a.print_job) return;
  const auto [page, q] = page_point(a, vp, px);
  if (page < 0 || page >= int(a.print_job->layout.pages.size())) return;
  const print::Page& pg = a.print_job->layout.pages[page];
  if (pg.tile) {
    a.ctl.set_status("This piece is tiled over several pages; only pieces that fit a page can be moved.");
    return;
  }
  for (size_t i = 0; i < pg.items.size(); ++i)
    if (print::placed_box(a.print_job->pieces[pg.items[i].piece], pg.items[i]).contains(q)) {
      a.drag_page = page;
      a.drag_item = static_cast<int>(i);
      a.drag_delta.setZero();
      return;
    }
}

// A dropped piece becomes a manual position in the design's print options (undoable), if the printable
// layout accepts it (designer/pages.hpp); otherwise the status bar says why and nothing changes.
void drop_placement(App& a) {
  const int page = a.drag_page, index = a.drag_item;
  a.drag_page = a.drag_item = -1;
  if (!a.print_job || a.drag_delta.norm() < 0.05) return;
  try {
    a.doc.set_print(place_piece(a.doc.state(), *a.print_job, page, index, a.drag_delta));
    a.ctl.set_status("Placed the piece by hand (saved with the design's print options).");
  } catch (const std::exception& e) {
    a.ctl.set_status(std::string("cannot place it there: ") + e.what());
  }
}

// The 2D view in page mode: the printable pattern's pages side by side, as pattern.pdf will print them
// (pieces turned and placed, tiles clipped to their windows, test squares, seam numbers).
void draw_pages(App& a, const Viewport& vp, ImDrawList* dl) {
  if (a.doc.empty()) return;
  if (!a.print_job || a.print_revision != a.doc.revision()) {
    try {
      const auto& design = a.doc.state().design;
      const print::PrintOptions opt =
          design.print.is_null() ? print::PrintOptions{} : print::read_print_options(design.print, "$.print");
      a.print_job = print::make_print_job(a.doc.model(), opt, "design");
      a.print_revision = a.doc.revision();
      a.pages_fitted = false;
    } catch (const std::exception& e) {
      a.ctl.set_status(std::string("pages: ") + e.what());
      a.ctl.show_pages = false;
      return;
    }
  }
  const print::PrintJob& job = *a.print_job;
  const double W = job.layout.format.width, H = job.layout.format.height, gap = 2.0;
  const size_t n = job.layout.pages.size();
  if (!a.pages_fitted) {
    a.view2d_center = {0.5 * (n * (W + gap) - gap), 0.5 * H};
    a.view2d_scale = 0.9 * std::min(vp.width / std::max(n * (W + gap), 1.0), vp.height / H);
    a.pages_fitted = true;
  }
  auto screen = [&](size_t page, const Eigen::Vector2d& q) {  // page cm, y down
    return ImVec2(float(vp.x + 0.5 * vp.width + (page * (W + gap) + q.x() - a.view2d_center.x()) * a.view2d_scale),
                  float(vp.y + 0.5 * vp.height + (q.y() - a.view2d_center.y()) * a.view2d_scale));
  };
  for (size_t pi = 0; pi < n; ++pi) {
    const print::Page& page = job.layout.pages[pi];
    dl->AddRectFilled(screen(pi, {0, 0}), screen(pi, {W, H}), IM_COL32(255, 255, 255, 255));
    dl->AddRect(screen(pi, {0, 0}), screen(pi, {W, H}), IM_COL32(150, 150, 150, 255));
    dl->AddRect(screen(pi, page.test_square.min()), screen(pi, page.test_square.max()), IM_COL32(60, 60, 60, 255));
    const std::string label = std::to_string(pi + 1);
    const ImVec2 corner = screen(pi, {0, 0});
    dl->AddText(ImVec2(corner.x, corner.y - 16), IM_COL32(90, 90, 90, 255), ("page " + label).c_str());
    for (const print::Placement& item : page.items) {
      const print::Piece& piece = job.pieces[item.piece];
      const Eigen::AlignedBox2d clip = item.clip ? *item.clip : Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), Eigen::Vector2d(W, H));
      dl->PushClipRect(screen(pi, clip.min()), screen(pi, clip.max()), true);
      const print::PageMap to_page(piece, item);
      auto loop = [&](const Polyline2& l, ImU32 col, float width) {
        std::vector<ImVec2> pts;
        for (const auto& q : l) pts.push_back(screen(pi, to_page(q)));
        dl->AddPolyline(pts.data(), int(pts.size()), col, ImDrawFlags_Closed, width);
      };
      const bool dragged = int(pi) == a.drag_page && &item - page.items.data() == a.drag_item;
      if (dragged) {
        dl->PopClipRect();
        dl->PushClipRect(screen(pi, {-1e4, -1e4}), screen(pi, {1e4, 1e4}), true);
      }
      const Eigen::Vector2d shift = dragged ? a.drag_delta : Eigen::Vector2d::Zero();
      auto loop_at = [&](const Polyline2& l, ImU32 col, float width) {
        std::vector<ImVec2> pts;
        for (const auto& q : l) pts.push_back(screen(pi, to_page(q) + shift));
        dl->AddPolyline(pts.data(), int(pts.size()), col, ImDrawFlags_Closed, width);
      };
      if (dragged) {
        for (const auto& l : piece.cut) loop_at(l, IM_COL32(30, 110, 230, 255), 2.0f);
        dl->PopClipRect();
        continue;
      }
      for (const auto& l : piece.cut) loop(l, IM_COL32(30, 30, 30, 255), 1.5f);
      for (const auto& l : piece.sewing) loop(l, IM_COL32(120, 120, 200, 255), 1.0f);
      for (const auto& side : piece.sides) {
        const std::string num = std::to_string(side.seam_id);
        dl->AddText(screen(pi, to_page(side.label_at)), IM_COL32(40, 40, 40, 255), num.c_str());
      }
      dl->PopClipRect();
    }
  }
}

// The 2D pattern view, drawn with ImGui's draw list: pieces side by side (left drag moves one), seam
// numbers on both sides, and the connector lines of Figure 8.
void draw_2d(App& a, const Viewport& vp) {
  const Model& m = a.doc.model();
  ImGui::SetNextWindowPos(ImVec2(float(vp.x), float(vp.y)));
  ImGui::SetNextWindowSize(ImVec2(float(vp.width), float(vp.height)));
  ImGui::Begin("pattern", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoBringToFrontOnFocus |
                   ImGuiWindowFlags_NoScrollWithMouse);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(ImVec2(float(vp.x), float(vp.y)), ImVec2(float(vp.x + vp.width), float(vp.y + vp.height)),
                    IM_COL32(255, 255, 252, 255));
  const auto& patches = m.pattern.patches;
  if (a.ctl.show_pages != a.showing_pages) {  // switched: fit the new contents to the view
    a.showing_pages = a.ctl.show_pages;
    a.pages_fitted = false;
    a.piece_offset.clear();
    a.laid_out_revision = ~0ull;
  }
  if (a.ctl.show_pages) {
    draw_pages(a, vp, dl);
    if (ImGui::IsWindowHovered()) {
      ImGuiIO& io = ImGui::GetIO();
      if (io.MouseWheel != 0) a.view2d_scale *= std::pow(1.15, io.MouseWheel);
      if (ImGui::IsMouseDragging(ImGuiMouseButton_Right))
        a.view2d_center -= Eigen::Vector2d(io.MouseDelta.x, io.MouseDelta.y) / a.view2d_scale;
      if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) pick_placement(a, vp, io.MousePos);
    }
    if (a.drag_item >= 0 && ImGui::IsMouseDown(ImGuiMouseButton_Left))
      a.drag_delta += Eigen::Vector2d(ImGui::GetIO().MouseDelta.x, ImGui::GetIO().MouseDelta.y) / a.view2d_scale;
    if (a.drag_item >= 0 && !ImGui::IsMouseDown(ImGuiMouseButton_Left)) drop_placement(a);
    ImGui::End();
    return;
  }
  const auto& shapes = piece_shapes(a);
  if (a.laid_out_revision != a.doc.revision() && a.piece_offset.size() != patches.size()) {
    // Automatic layout: pieces in a row, left to right, with a 2 cm gap.
    a.piece_offset.clear();
    double x = 0.0, h = 1.0;
    for (const auto& shape : shapes) {
      a.piece_offset.push_back(Eigen::Vector2d(x - shape.box.min().x(), -shape.box.min().y()));
      x += shape.box.sizes().x() + 2.0;
      h = std::max(h, shape.box.max().y());
    }
    if (x > 0) {
      a.view2d_center = {0.5 * (x - 2.0), 0.5 * h};
      a.view2d_scale = 0.85 * std::min(vp.width / std::max(x, 1.0), vp.height / h);
    }
  }
  a.laid_out_revision = a.doc.revision();
  auto to_screen = [&](size_t pi, const Eigen::Vector2d& uv) {
    const Eigen::Vector2d q = uv + (pi < a.piece_offset.size() ? a.piece_offset[pi] : Eigen::Vector2d::Zero());
    return ImVec2(float(vp.x + 0.5 * vp.width + (q.x() - a.view2d_center.x()) * a.view2d_scale),
                  float(vp.y + 0.5 * vp.height - (q.y() - a.view2d_center.y()) * a.view2d_scale));
  };
  for (size_t pi = 0; pi < patches.size(); ++pi) {
    const Patch& p = patches[pi];
    const designer::PieceShape& shape = shapes[pi];
    const float* c = kPalette[pi % (sizeof kPalette / sizeof kPalette[0])];
    const ImU32 fill = IM_COL32(int(255 * c[0]), int(255 * c[1]), int(255 * c[2]), 255);
    const unsigned tex = texture_of(a, p.id);
    if (tex) {
      // The image over the piece's (u, v) box, as on the 3D surface.
      const Eigen::Vector2d lo = shape.box.min();
      const Eigen::Vector2d size = shape.box.sizes().cwiseMax(Eigen::Vector2d(1e-6, 1e-6));
      dl->PushTextureID(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(tex)));
      for (const auto& t : shape.fill) {
        dl->PrimReserve(3, 3);
        const ImDrawIdx first = static_cast<ImDrawIdx>(dl->_VtxCurrentIdx);
        for (int k = 0; k < 3; ++k) dl->PrimWriteIdx(static_cast<ImDrawIdx>(first + k));
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector2d& q = t[k];
          dl->PrimWriteVtx(to_screen(pi, q),
                           ImVec2(float((q.x() - lo.x()) / size.x()), float(1.0 - (q.y() - lo.y()) / size.y())),
                           IM_COL32_WHITE);
        }
      }
      dl->PopTextureID();
    } else {
      // Without ImGui's anti-aliased fringe: it triples the vertices of every one of the piece's triangles
      // and shows the inner edges as faint lines; the outline below is drawn anti-aliased.
      const ImDrawListFlags flags = dl->Flags;
      dl->Flags &= ~ImDrawListFlags_AntiAliasedFill;
      for (const auto& t : shape.fill)
        dl->AddTriangleFilled(to_screen(pi, t[0]), to_screen(pi, t[1]), to_screen(pi, t[2]), fill);
      dl->Flags = flags;
    }
    for (const auto& loop : shape.loops) {
      std::vector<ImVec2> pts;
      for (const auto& q : loop) pts.push_back(to_screen(pi, q));
      const bool selected = int(pi) == a.selected_piece;
      dl->AddPolyline(pts.data(), int(pts.size()), selected ? IM_COL32(30, 110, 230, 255) : IM_COL32(90, 60, 40, 255),
                      ImDrawFlags_Closed, selected ? 3.5f : 2.0f);
    }
  }
  // Seam numbers at the middle of each side; connectors between the two sides.
  auto index_of = [&](int32_t id) {
    for (size_t i = 0; i < patches.size(); ++i)
      if (patches[i].id == id) return i;
    return size_t(0);
  };
  for (const Seam& seam : m.pattern.seams) {
    ImVec2 mid[2] = {};
    for (int s = 0; s < 2; ++s) {
      const size_t pi = index_of(seam.sides[s].patch);
      const auto& vs = seam.sides[s].vertices;
      if (vs.empty()) continue;
      mid[s] = to_screen(pi, patches[pi].uv(vs[vs.size() / 2]));
      const std::string label = std::to_string(seam.id);
      dl->AddText(ImVec2(mid[s].x + 4, mid[s].y - 8), IM_COL32(40, 40, 40, 255), label.c_str());
    }
    if (a.ctl.connectors) dl->AddLine(mid[0], mid[1], IM_COL32(200, 60, 60, 200), 1.5f);
  }
  if (patches.empty()) dl->AddText(ImVec2(float(vp.x + 12), float(vp.y + 12)), IM_COL32(120, 120, 120, 255), "2D pattern");
  // Interaction: wheel zoom, right drag pan, left drag moves the piece under the cursor.
  if (ImGui::IsWindowHovered()) {
    ImGuiIO& io = ImGui::GetIO();
    if (io.MouseWheel != 0) a.view2d_scale *= std::pow(1.15, io.MouseWheel);
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Right))
      a.view2d_center -= Eigen::Vector2d(io.MouseDelta.x, -io.MouseDelta.y) / a.view2d_scale;
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
      a.dragging_piece = -1;
      for (size_t pi = 0; pi < patches.size() && a.dragging_piece < 0; ++pi) {
        for (const auto& t : shapes[pi].fill) {
          const ImVec2 p0 = to_screen(pi, t[0]), p1 = to_screen(pi, t[1]), p2 = to_screen(pi, t[2]);
          auto side = [&](ImVec2 u, ImVec2 v) { return (v.x - u.x) * (io.MousePos.y - u.y) - (v.y - u.y) * (io.MousePos.x - u.x); };
          const float d1 = side(p0, p1), d2 = side(p1, p2), d3 = side(p2, p0);
          if ((d1 >= 0 && d2 >= 0 && d3 >= 0) || (d1 <= 0 && d2 <= 0 && d3 <= 0)) {
            a.dragging_piece = int(pi);
            break;
          }
        }
      }
      a.selected_piece = a.dragging_piece;  // a click on the background deselects
    }
  }
  if (a.dragging_piece >= int(a.piece_offset.size())) a.dragging_piece = -1;  // the pattern changed meanwhile
  if (a.dragging_piece >= 0 && ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {
    const ImGuiIO& io = ImGui::GetIO();
    a.piece_offset[a.dragging_piece] += Eigen::Vector2d(io.MouseDelta.x, -io.MouseDelta.y) / a.view2d_scale;
  }
  if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) a.dragging_piece = -1;
  ImGui::End();
}

// The movable split between the 3D and 2D views: a thin handle on their border.
void draw_splitter(App& a, const Viewport& view3d, int width) {
  ImGui::SetNextWindowPos(ImVec2(float(view3d.x + view3d.width - 3), float(view3d.y)));
  ImGui::SetNextWindowSize(ImVec2(6, float(view3d.height)));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  ImGui::Begin("split", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoBackground);
  ImGui::InvisibleButton("##split", ImVec2(6, float(view3d.height)));
  if (ImGui::IsItemHovered() || ImGui::IsItemActive()) ImGui::SetMouseCursor(ImGuiMouseCursor_ResizeEW);
  if (ImGui::IsItemActive()) a.split = std::clamp(a.split + ImGui::GetIO().MouseDelta.x / std::max(width, 1), 0.25, 0.85);
  ImGui::End();
  ImGui::PopStyleVar();
}

// Opens a design file in place of the document (the running operation cancelled first); a file that
// cannot be opened leaves the document as it was and says why.
void open_now(App& a, const std::filesystem::path& path) {
  try {
    a.session.cancel_all();
    a.session.poll();
    a.doc.replace(open_design(path, a.registry, {}));
    a.doc.path = path;
    a.save_box = path.string();
    a.framed = false;
    a.ctl.set_status("Opened " + path.string() + ".");
  } catch (const std::exception& e) {
    a.ctl.set_status(e.what());
  }
}

// Unsaved changes are not dropped without asking (draw_dialogs asks).
void open_file(App& a, const std::filesystem::path& path) {
  if (a.doc.dirty && !a.doc.empty()) a.pending_open = path;
  else open_now(a, path);
}

void save_file(App& a, const std::filesystem::path& path) {
  if (a.ctl.save(path)) a.save_box = path.string();
}

void start_browse(App& a, App::Browse mode) {
  std::error_code ec;
  const std::filesystem::path current = std::filesystem::absolute(a.save_box.empty() ? "design.json" : a.save_box, ec);
  if (ec || !a.browser.open(current.parent_path())) a.browser.open(std::filesystem::current_path(ec));
  a.browse_name = mode == App::Browse::SaveAs ? current.filename().string() : std::string();
  a.browse = mode;
  a.browse_started = false;
}

// The Open / Save As dialog and the two questions that may follow it.
void draw_dialogs(App& a) {
  if (a.browse != App::Browse::None) {
    const bool opening = a.browse == App::Browse::Open;
    const char* title = opening ? "Open a design" : "Save the design as";
    if (!a.browse_started) {
      ImGui::OpenPopup(title);
      a.browse_started = true;
    }
    ImGui::SetNextWindowSize(ImVec2(520, 420), ImGuiCond_Appearing);
    if (ImGui::BeginPopupModal(title, nullptr)) {
      ImGui::TextUnformatted(a.browser.folder().string().c_str());
      if (button(a, title, "Up")) a.browser.up();
      ImGui::SameLine();
      if (button(a, title, "Refresh")) a.browser.refresh();
      ImGui::BeginChild("entries", ImVec2(0, -3.0f * ImGui::GetFrameHeightWithSpacing()), true);
      std::string picked;  // applied after the loop: entering a folder replaces the listing
      for (const auto& e : a.browser.entries()) {
        const std::string label = e.folder ? e.name + "/" : e.name;
        if (ImGui::Selectable(label.c_str(), !e.folder && e.name == a.browse_name, ImGuiSelectableFlags_AllowDoubleClick)) {
          if (!e.folder) a.browse_name = e.name;
          if (e.folder || ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) picked = e.name;
        }
      }
      ImGui::EndChild();
      char name[512];
      std::snprintf(name, sizeof name, "%s", a.browse_name.c_str());
      ImGui::SetNextItemWidth(-1.0f);
      if (ImGui::InputTextWithHint("##name", "design.json", name, sizeof name)) a.browse_name = name;
      if (!a.browser.error().empty()) ImGui::TextColored(ImVec4(0.75f, 0.15f, 0.1f, 1.0f), "%s", a.browser.error().c_str());
      if (button(a, title, opening ? "Open" : "Save")) picked = a.browse_name;
      ImGui::SameLine();
      bool done = button(a, title, "Cancel") || ImGui::IsKeyPressed(ImGuiKey_Escape);
      if (!picked.empty() && a.browser.pick(picked)) {
        std::filesystem::path path = a.browser.chosen();
        if (opening) {
          open_file(a, path);
        } else {
          if (!path.has_extension()) path += ".json";
          std::error_code ec;
          if (std::filesystem::exists(path, ec)) a.pending_save = path;
          else save_file(a, path);
        }
        done = true;
      }
      if (done) {
        a.browse = App::Browse::None;
        ImGui::CloseCurrentPopup();
      }
      ImGui::EndPopup();
    } else {
      a.browse = App::Browse::None;
    }
  }
  // A question about a pending file: `yes` runs it, `no` drops it; either way it is answered.
  auto ask = [&a](std::filesystem::path& pending, const char* title, const std::string& text, const char* yes,
                  const char* no, auto&& on_yes) {
    if (pending.empty()) return;
    ImGui::OpenPopup(title);
    if (!ImGui::BeginPopupModal(title, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
    ImGui::TextUnformatted(text.c_str());
    if (button(a, title, yes)) {
      const auto path = pending;
      pending.clear();
      on_yes(path);
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (button(a, title, no)) {
      pending.clear();
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  };
  ask(a.pending_open, "Unsaved changes",
      "The design has changes that are not saved.\nOpen " + a.pending_open.filename().string() + " and drop them?",
      "Open it", "Keep editing", [&](const std::filesystem::path& p) { open_now(a, p); });
  ask(a.pending_save, "Replace the file?", a.pending_save.string() + " already exists. Replace it?", "Replace", "Cancel",
      [&](const std::filesystem::path& p) { save_file(a, p); });
}

void draw_toolbar(App& a, int width) {
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(float(width), float(kToolbarHeight)));
  ImGui::Begin("toolbar", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove);
  const bool busy = a.session.busy();
  ImGui::BeginDisabled(!a.doc.can_undo() && !busy);
  if (button(a, "toolbar", "Undo")) a.ctl.undo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!a.doc.can_redo());
  if (button(a, "toolbar", "Redo")) a.ctl.redo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::SetNextItemWidth(110);
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s", a.save_box.c_str());
  if (ImGui::InputText("##file", buf, sizeof buf)) a.save_box = buf;
  ImGui::SameLine();
  if (button(a, "toolbar", "Save")) a.ctl.save(a.save_box);
  ImGui::SameLine();
  if (button(a, "toolbar", "Save as")) start_browse(a, App::Browse::SaveAs);
  ImGui::SameLine();
  if (button(a, "toolbar", "Open")) start_browse(a, App::Browse::Open);
  ImGui::SameLine();
  ImGui::BeginDisabled(a.doc.empty());
  if (button(a, "toolbar", "Export")) {
    try {
      const std::filesystem::path dir = std::filesystem::path(a.save_box).replace_extension("");
      std::filesystem::create_directories(dir);
      const auto job = print::make_print_job(a.doc.model(), print::PrintOptions{}, dir.filename().string());
      write_outputs(dir, a.doc.model(), a.doc.state().reports, print::printable_files(job));
      a.ctl.set_status("Exported model.obj, pattern.json and pattern.pdf to " + dir.string() + "/.");
    } catch (const std::exception& e) {
      a.ctl.set_status(e.what());
    }
  }
  ImGui::EndDisabled();
  // Gestures: the ones whose operation has not landed are shown disabled.
  for (GestureKind k : {GestureKind::Cut, GestureKind::Part, GestureKind::Pull}) {
    ImGui::SameLine();
    ImGui::BeginDisabled(!gesture_available(k, a.registry));
    ImGui::SmallButton(gesture_name(k));
    ImGui::EndDisabled();
  }
  ImGui::SameLine();
  ImGui::BeginDisabled(true);
  ImGui::SmallButton("seam mode");
  ImGui::SameLine();
  ImGui::SmallButton("erase mode");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::SetNextItemWidth(86);
  char tbuf[512];
  std::snprintf(tbuf, sizeof tbuf, "%s", a.texture_box.c_str());
  if (ImGui::InputTextWithHint("##texture", "image.png", tbuf, sizeof tbuf)) a.texture_box = tbuf;
  ImGui::SameLine();
  ImGui::BeginDisabled(a.selected_piece < 0 || a.texture_box.empty());
  if (button(a, "toolbar", "Texture")) {
    // read it again: it may have changed
    if (auto it = a.textures.find(designer::image_path(a.texture_box)); it != a.textures.end()) {
      a.renderer.delete_texture(it->second);
      a.textures.erase(it);
    }
    a.ctl.set_texture(static_cast<size_t>(a.selected_piece), a.texture_box);
  }
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(a.selected_piece < 0);
  if (button(a, "toolbar", "Colour")) a.ctl.set_texture(static_cast<size_t>(a.selected_piece), "");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90);
  ImGui::SliderInt("smooth", &a.ctl.subdivision, 0, 3);
  ImGui::SameLine();
  ImGui::Checkbox("connectors", &a.ctl.connectors);
  ImGui::SameLine();
  ImGui::BeginDisabled(a.doc.empty());
  ImGui::Checkbox("pages", &a.ctl.show_pages);
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (button(a, "toolbar", "?")) a.ctl.show_help = !a.ctl.show_help;
  ImGui::End();
}

void draw_status(App& a, int width, int height) {
  ImGui::SetNextWindowPos(ImVec2(0, float(height - kStatusHeight)));
  ImGui::SetNextWindowSize(ImVec2(float(width), float(kStatusHeight)));
  ImGui::Begin("status", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove);
  if (auto live = a.session.live()) {
    ImGui::Text("%s: %s, fit iteration %d, %lld cycles, fit error %.3f cm    (Esc cancels)", live->op.c_str(),
                live->progress.at_equilibrium ? "fitting" : "inflating", live->progress.fit_iterations,
                static_cast<long long>(live->progress.cycles), live->progress.error_mean);
  } else {
    const Model& m = a.doc.model();
    ImGui::Text("%s    %d vertices, %zu pieces", a.ctl.status().c_str(), m.mesh.num_vertices(), m.pattern.patches.size());
  }
  ImGui::End();
}

void draw_overlays(App& a, const Viewport& vp) {
  ImDrawList* fg = ImGui::GetForegroundDrawList();
  const auto& s = a.ctl.stroke();
  if (s.size() > 1) {
    std::vector<ImVec2> pts;
    for (const auto& p : s) pts.push_back(ImVec2(float(p.x()), float(p.y())));
    fg->AddPolyline(pts.data(), int(pts.size()), IM_COL32(40, 40, 40, 255), 0, 2.5f);
  }
  if (a.doc.empty() && !a.session.busy() && s.empty())
    fg->AddText(ImVec2(float(vp.x + 16), float(vp.y + 16)), IM_COL32(110, 110, 110, 255),
                "Draw the outline of your toy (press F1 for help)");
  if (a.ctl.show_help) {
    ImGui::SetNextWindowPos(ImVec2(float(vp.x + 20), float(vp.y + 40)));
    ImGui::Begin("Gestures and keys", &a.ctl.show_help, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoMove);
    const std::string help = help_text(a.registry);
    ImGui::TextUnformatted(help.c_str());
    ImGui::End();
  }
  if (a.offer_recovery) {
    ImGui::OpenPopup("Recover");
    if (ImGui::BeginPopupModal("Recover", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::Text("The last session ended with unsaved work. Restore that design?");
      if (button(a, "Recover", "Restore")) {
        try {
          a.doc.replace(open_design(a.recovery, a.registry, {}));
          a.doc.dirty = true;
          a.framed = false;
          a.ctl.set_status("Restored the design from the last session.");
        } catch (const std::exception& e) {
          a.ctl.set_status(std::string("could not restore: ") + e.what());
        }
        a.offer_recovery = false;
        ImGui::CloseCurrentPopup();
      }
      ImGui::SameLine();
      if (button(a, "Recover", "Discard")) {
        clear_recovery(a.recovery);
        a.offer_recovery = false;
        ImGui::CloseCurrentPopup();
      }
      ImGui::EndPopup();
    }
  }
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
  return stbi_write_png(path.c_str(), fw, fh, 4, flipped.data(), fw * 4) != 0;
}

bool parse_args(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) throw std::runtime_error(s + " needs a value");
      out = argv[++i];
    };
    if (s == "--help" || s == "-h") {
      std::cout << kUsage;
      return false;
    } else if (s == "--replay") value(a.replay);
    else if (s == "--screenshot") value(a.screenshot);
    else if (s == "--save") value(a.save);
    else if (s == "--export") value(a.export_dir);
    else if (s == "--frame-stats") value(a.frame_stats);
    else if (s == "--recovery") value(a.recovery);
    else if (s == "--edge-length") {
      std::string v;
      value(v);
      char* end = nullptr;
      a.edge_length = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end || !(a.edge_length >= 0.01 && a.edge_length <= 100))
        throw std::runtime_error("--edge-length needs a length in cm from 0.01 to 100, not \"" + v + "\"");
    }
    else if (s == "--samples") {
      std::string v;
      value(v);
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (end == v.c_str() || *end || n < 0 || n > 16)
        throw std::runtime_error("--samples needs a number of samples per pixel from 0 to 16, not \"" + v + "\"");
      a.samples = static_cast<int>(n);
    }
    else if (s == "--size") {
      std::string v;
      value(v);
      if (std::sscanf(v.c_str(), "%dx%d", &a.width, &a.height) != 2 || a.width < 64 || a.height < 64 || a.width > 8192 ||
          a.height > 8192)
        throw std::runtime_error("--size needs WxH in pixels, 64 to 8192, not \"" + v + "\"");
      a.size_given = true;
    } else if (!s.empty() && s[0] == '-') throw std::runtime_error("unknown option " + s);
    else if (a.design.empty()) a.design = s;
    else throw std::runtime_error("more than one design file given");
  }
  return true;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

void write_frame_stats(const App& a, const std::string& path, int vertices) {
  auto obj = [](const std::vector<double>& v) {
    const double mean = v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    return nlohmann::json{{"frames", v.size()}, {"mean_ms", mean}, {"p50_ms", percentile(v, 0.5)},
                          {"p95_ms", percentile(v, 0.95)}, {"max_ms", v.empty() ? 0.0 : *std::max_element(v.begin(), v.end())}};
  };
  auto split = [&](const std::vector<double>& all, bool busy) {
    std::vector<double> v;
    for (size_t i = 0; i < all.size(); ++i)
      if (a.frame_busy[i] == busy) v.push_back(all[i]);
    return obj(v);
  };
  const nlohmann::json stats = {
      {"cloth_vertices", vertices},
      {"subdivision_level", a.shown_level},
      {"display_triangles", a.shown_triangles},
      {"while_solving", {{"frame", split(a.frame_ms, true)}, {"window_thread_work", split(a.work_ms, true)},
                         {"window_logic", split(a.logic_ms, true)}}},
      {"idle", {{"frame", split(a.frame_ms, false)}, {"window_thread_work", split(a.work_ms, false)},
                {"window_logic", split(a.logic_ms, false)}}}};
  std::ofstream(path) << stats.dump(2) << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  ReplayScript script;
  try {
    if (!parse_args(argc, argv, args)) return 0;
    if (!args.replay.empty()) {
      script = load_replay(args.replay);
      if (!args.size_given) args.width = script.width, args.height = script.height;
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
    glfwTerminate();
    return 1;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(args.replay.empty() ? 1 : 0);
  int status = 0;
  {
    App a;
    g_app = &a;
    a.window = window;
    a.replaying = !args.replay.empty();
    a.hand = glfwCreateStandardCursor(GLFW_HAND_CURSOR);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::StyleColorsLight();
    ImGui_ImplGlfw_InitForOpenGL(window, false);
    ImGui_ImplOpenGL3_Init("#version 330");
    glfwSetMouseButtonCallback(window, on_mouse_button);
    glfwSetCursorPosCallback(window, on_cursor);
    glfwSetScrollCallback(window, on_scroll);
    glfwSetKeyCallback(window, on_key);
    glfwSetCharCallback(window, [](GLFWwindow* w, unsigned c) {
      g_app->calm_frames = 0;
      ImGui_ImplGlfw_CharCallback(w, c);
    });
    // A resized or uncovered window is drawn anew (and ImGui's layout settles over a few frames).
    glfwSetFramebufferSizeCallback(window, [](GLFWwindow*, int, int) { g_app->calm_frames = 0; });
    glfwSetWindowRefreshCallback(window, [](GLFWwindow*) { g_app->calm_frames = 0; });
    std::string gl_error;
    if (!a.renderer.init(gl_error)) {
      std::cerr << "plushie-gui: " << gl_error << '\n';
      status = 1;
    }
    if (args.edge_length > 0) a.doc.set_edge_length(args.edge_length);
    a.recovery = args.recovery.empty() ? default_recovery_path() : std::filesystem::path(args.recovery);
    if (!a.replaying && std::filesystem::exists(a.recovery)) a.offer_recovery = true;
    if (!args.design.empty() && status == 0) {
      try {
        a.doc.replace(open_design(args.design, a.registry, {}));
        a.doc.path = args.design;
        a.save_box = args.design;
        a.framed = false;
      } catch (const std::exception& e) {
        std::cerr << "plushie-gui: " << e.what() << '\n';
        status = 2;
      }
    }
    size_t step = 0;
    int frames_left = 0;
    while (status == 0 && !glfwWindowShouldClose(window)) {
      const auto t0 = Clock::now();
      // With no operation running, no surface being refined and no input for a few frames, every frame
      // would be the last one again: wait for input instead (at most half a second, for anything timed).
      // A software renderer otherwise keeps both cores busy drawing an unchanged window.
      const auto shown_surface = a.surfaces.latest();
      const bool refining = a.request_serial > 0 && (!shown_surface || shown_surface->serial < a.request_serial);
      const bool calm = !a.replaying && !a.session.busy() && !refining && a.calm_frames >= 3 &&
                        !ImGui::IsAnyItemActive() && !ImGui::IsAnyMouseDown();
      if (calm) glfwWaitEventsTimeout(0.5);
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
      if (a.replaying) {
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
              status = 1;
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
          glfwSetWindowShouldClose(window, GLFW_TRUE);
        }
      }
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
        if (on != a.hand_on) glfwSetCursor(window, on ? a.hand : nullptr), a.hand_on = on;
      }
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      if (!a.ui_mouse.empty()) {  // a replay's press, after the backend has read the real mouse
        ImGuiIO& io = ImGui::GetIO();
        io.MousePos = a.ui_mouse.front().pos;
        io.MouseDown[0] = a.ui_mouse.front().down;
        a.ui_mouse.pop_front();
      }
      ImGui::NewFrame();
      draw_toolbar(a, ww);
      draw_2d(a, view2d);
      draw_splitter(a, a.ctl.view3d, ww);
      draw_status(a, ww, wh);
      draw_overlays(a, a.ctl.view3d);
      draw_dialogs(a);
      ImGui::Render();
      a.buttons.swap(a.buttons_drawn);
      a.buttons_drawn.clear();
      glViewport(0, 0, fw, fh);
      glClearColor(0.9f, 0.9f, 0.9f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      a.gl_start_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      a.refine_ms = 0.0;
      draw_3d(a, a.ctl.view3d, fh, fb_scale, !screenshot_now.empty());
      if (a.uploaded_serial != uploaded_before) a.calm_frames = 0;
      a.logic_ms.push_back(a.gl_start_ms + a.refine_ms);
      glViewport(0, 0, fw, fh);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      if (!screenshot_now.empty() && !write_screenshot(window, screenshot_now)) {
        std::cerr << "plushie-gui: cannot write " << screenshot_now << '\n';
        status = 1;
      }
      // The window thread's own work ends here; the swap waits for the rasterizer (a GPU, or Mesa's
      // llvmpipe threads under Xvfb) and the X server.
      a.work_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      glfwSwapBuffers(window);
      a.frame_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      a.frame_busy.push_back(a.session.busy());
      if (a.replaying && glfwWindowShouldClose(window) && !args.screenshot.empty()) {
        // The final frame, drawn once more into the back buffer for the file.
        glViewport(0, 0, fw, fh);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        draw_3d(a, a.ctl.view3d, fh, fb_scale, true);
        glViewport(0, 0, fw, fh);
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        if (!write_screenshot(window, args.screenshot)) {
          std::cerr << "plushie-gui: cannot write " << args.screenshot << '\n';
          status = 1;
        }
      }
    }
    if (status == 0 && a.replaying) {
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
    }
    if (!args.frame_stats.empty()) write_frame_stats(a, args.frame_stats, a.drawn_vertices);
    // A clean exit with everything saved leaves nothing to recover; unsaved work stays in the recovery
    // file and is offered at the next start.
    if (status == 0 && !a.replaying && !a.doc.dirty) clear_recovery(a.recovery);
    for (const auto& [path, tex] : a.textures) a.renderer.delete_texture(tex);
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyCursor(a.hand);
    g_app = nullptr;
  }
  glfwDestroyWindow(window);
  glfwTerminate();
  return status;
}
