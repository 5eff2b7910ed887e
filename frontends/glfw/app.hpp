#pragma once
// The designer window's state (App), the small helpers on it (buttons, textures, piece shapes, face
// colours), and the GLFW input that feeds it.
#include <imgui.h>

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/print/print.hpp"
#include "frontends/designer/controller.hpp"
#include "frontends/designer/file_browser.hpp"
#include "frontends/designer/piece_fill.hpp"
#include "frontends/glfw/args.hpp"
#include "frontends/glfw/renderer.hpp"
#include "frontends/glfw/subdivision.hpp"
#include "ops/registry.hpp"

struct GLFWwindow;
struct GLFWcursor;

namespace plushie::gui {

struct App {
  GLFWwindow* window = nullptr;
  OperationRegistry registry = ops::default_registry();
  designer::Document doc;
  designer::Camera camera;
  designer::Session session{doc, registry};
  designer::Controller ctl{doc, session, camera, registry};
  Renderer renderer;
  SurfaceWorker surfaces;  // refines the display surface off the window thread
  uint64_t requested_key = ~0ull, request_serial = 0, uploaded_serial = 0;
  int shown_level = 0;
  size_t shown_triangles = 0;
  std::shared_ptr<const SimMesh> doc_mesh;  // the document's mesh, shared with the surface worker
  std::deque<designer::InputEvent> events;
  double split = 0.62;  // 3D view's share of the width
  // 2D view
  Eigen::Vector2d view2d_center{0, 0};
  double view2d_scale = 8.0;  // px per cm
  std::vector<Eigen::Vector2d> piece_offset;  // per patch index
  std::vector<designer::PieceShape> piece_shapes;  // per patch index, of the document's revision below
  uint64_t shapes_revision = ~0ull;
  uint64_t laid_out_revision = ~0ull;
  int dragging_piece = -1;
  int pulling_piece = -1;                // a piece whose edge is being pulled in the 2D view (pattern-pull)
  std::vector<Eigen::Vector2d> pull_uv;  // ... the grab and the cursor's positions, in its (u, v)
  uint64_t seen_revision = 0;
  bool framed = true;  // false: bring the model into view at the next change (after open)
  std::string save_box = "design.json";
  std::filesystem::path recovery;
  bool offer_recovery = false;
  bool replaying = false;
  std::vector<double> frame_ms;
  std::vector<bool> frame_busy;
  std::vector<bool> frame_pulling;  // per frame: a live pull under way (the mouse held on a seam)
  std::vector<double> work_ms;  // per frame: the window thread's work before the buffer swap
  std::vector<double> logic_ms;  // per frame: input, session, ImGui, the surface request (no GL calls)
  double refine_ms = 0.0, gl_start_ms = 0.0;
  int drawn_vertices = 0;  // largest cloth mesh drawn (frame statistics)
  std::shared_ptr<const SurfaceUV> uv;  // the document pattern's (u, v), face-varying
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
  designer::FileBrowser browser;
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

// The window's callbacks, which reach `a` through GLFW's user pointer (cleared by remove_callbacks):
// mouse and keys become InputEvents (none while replaying), and ImGui sees them too.
void install_callbacks(App& a);
void remove_callbacks(App& a);

// The document at start, once the renderer is up: the edge length, the recovery file (offered unless
// replaying), the design named on the command line. The exit status: 2 when that design cannot be opened.
int start_document(App& a, const Args& args);

// No operation running, no surface being refined, no input for a few frames, nothing held down: the
// next frame would be the last one again.
bool calm(const App& a);

// The frame's queued input to the controller, finished operations to the document, and what a changed
// document resets (the recovery file, the framing, drags and the selection); the hand over a seam.
void update_state(App& a);

// ImGui::Button, with where it is drawn remembered for replays.
bool button(App& a, const std::string& window, const char* label);

// A patch's colour by its index (the paper's pastel cloth), RGB.
const float* patch_colour(size_t patch_index);
// The colour of each of `faces` faces, RGBA in patch order, for the renderer's buffer texture.
std::vector<float> face_colors(const Model& m, int32_t faces);

// The GL texture the document gives a piece (by patch id), 0 for its plain colour.
unsigned texture_of(App& a, int32_t patch_id);

// The document's pieces as the views draw them (outline, coarse fill, (u, v) box), made once per revision.
const std::vector<designer::PieceShape>& piece_shapes(App& a);

}  // namespace plushie::gui
