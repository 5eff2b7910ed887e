#pragma once
// The mapping from mouse and keys to camera moves and operations, apart from any window so that it is
// unit-tested and replayed without a screen (the GLFW frontend only translates its callbacks into
// InputEvents and draws what the controller and the document hold).
//
//   left drag near a seam line, on the background: pull the seam, the model following the cursor live;
//                               on release the pull op (grab and every cursor position) is submitted
//   left drag in the 3D view    sketch a stroke; on release it is classified (gesture.hpp) and submitted;
//                               a part is offered as two suggestions (fat, thin) shown as thumbnails:
//                               a click on one keeps it, Esc (or undo) takes neither
//   right drag                  orbit          middle drag, or shift + right drag: pan
//   wheel                       zoom about the cursor
//   Ctrl+Z / Ctrl+Shift+Z       undo / redo    Ctrl+S: save     Esc: cancel the running operation
//   F1 or H                     help overlay   0-3: display subdivision level    C: connector lines
//   P                           the 2D view shows the printable pages (docs/ops/print.md's layout)
#include <Eigen/Core>
#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "frontends/designer/camera.hpp"
#include "frontends/designer/gesture.hpp"
#include "frontends/designer/session.hpp"

namespace plushie::designer {

// Key codes: printable keys are their upper-case ASCII codes; the rest follow GLFW's numbering.
inline constexpr int kKeyEscape = 256;
inline constexpr int kKeyF1 = 290;
inline constexpr int kModShift = 1;
inline constexpr int kModCtrl = 2;

enum class MouseButton { Left, Right, Middle };

struct InputEvent {
  enum class Type { Down, Move, Up, Scroll, Key } type = Type::Move;
  Eigen::Vector2d pos{0, 0};  // window pixels
  MouseButton button = MouseButton::Left;
  double scroll = 0.0;        // wheel steps, positive away from the user (zoom in)
  int key = 0, mods = 0;
};

// The window's layout: a toolbar of 36 px on top, a status bar of 26 px below, the 3D view on the left
// `split` of the width and the 2D pattern view beside it. Replays and the window share it, so a recorded
// stroke means the same view-plane points everywhere.
inline constexpr int kToolbarHeight = 36;
inline constexpr int kStatusHeight = 26;
inline Viewport layout_view3d(int width, int height, double split = 0.62) {
  return {0, kToolbarHeight, static_cast<int>(split * width), std::max(1, height - kToolbarHeight - kStatusHeight)};
}

// Where the thumbnails of an offer's n alternatives are drawn and clicked: squares side by side in the 3D
// view's top right corner.
std::vector<Viewport> layout_thumbnails(const Viewport& view3d, size_t n);
// The alternatives that get a thumbnail (indices into `offered`): all but those refused; the status line
// says why those were.
std::vector<size_t> shown_candidates(const std::vector<CandidateView>& offered);

// An image path as the document keeps it: absolute, from the current folder when relative.
std::string image_path(const std::string& typed);

// Which gestures have an operation behind them (an operation that has not landed is shown disabled).
bool gesture_available(GestureKind kind, const OperationRegistry& registry);

class Controller {
 public:
  Controller(Document& doc, Session& session, Camera& camera, const OperationRegistry& registry);

  Viewport view3d;  // the 3D view's rectangle; the frontend sets it every frame

  void handle(const InputEvent& e);
  void undo();
  void redo();
  bool save(const std::filesystem::path& path);  // false with the reason in status()

  const std::vector<Eigen::Vector2d>& stroke() const { return stroke_; }  // being drawn, window pixels
  bool pulling() const { return drag_ == Drag::Pull; }  // a live pull: stroke() is the drag, not a sketch
  bool over_seam(const Eigen::Vector2d& px) const;  // the cursor would pull a seam here
  // Whether a window point lies over the document model's silhouette in the 3D view.
  bool over_model(const Eigen::Vector2d& px) const;

  const std::string& status() const { return status_; }
  void set_status(std::string s) { status_ = std::move(s); }
  bool show_help = false;
  bool connectors = false;
  bool show_pages = false;  // the 2D view shows the printable pages instead of the pieces in a row
  // Puts an image on piece `index` (0-based, pattern order), or removes it when path is empty: an
  // undoable change of the document (its design's "textures", by patch id), the path made absolute
  // (image_path) so that it survives a save elsewhere.
  bool set_texture(size_t index, const std::string& path);
  int subdivision = 2;  // display refinement level, 0-3
  GestureKind last_gesture = GestureKind::None;

  // Turns a finished stroke into an operation, or explains why not. Public for tests.
  void finish_stroke(const std::vector<Eigen::Vector2d>& stroke);

 private:
  enum class Drag { None, Stroke, Orbit, Pan, Pull };
  // The pull op from a drag's window points; live: it ends a live drag (its last shape stays shown).
  void finish_pull(const std::vector<Eigen::Vector2d>& drag, bool live = false);
  bool cancel_running();
  bool click_thumbnail(const Eigen::Vector2d& px);  // true when px was on one (the click is used)
  std::vector<std::vector<Eigen::Vector2d>> seam_lines() const;

  Document& doc_;
  Session& session_;
  Camera& camera_;
  const OperationRegistry& registry_;
  Drag drag_ = Drag::None;
  Eigen::Vector2d last_{0, 0};
  std::vector<Eigen::Vector2d> stroke_;
  std::string status_ = "Draw a closed outline to create a model.";
};

}  // namespace plushie::designer
