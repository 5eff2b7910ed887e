#include "frontends/designer/controller.hpp"

#include <algorithm>
#include <cmath>

#include "engine/query/surface_query.hpp"

namespace plushie::designer {

bool gesture_available(GestureKind kind, const OperationRegistry& registry) {
  switch (kind) {
    case GestureKind::Create: return registry.contains("create");
    case GestureKind::Cut: return registry.contains("cut");
    case GestureKind::Part: return registry.contains("part");
    case GestureKind::Pull: return registry.contains("pull");
    case GestureKind::None: break;
  }
  return false;
}

Controller::Controller(Document& doc, Session& session, Camera& camera, const OperationRegistry& registry)
    : doc_(doc), session_(session), camera_(camera), registry_(registry) {}

bool Controller::over_model(const Eigen::Vector2d& px) const {
  const Model& m = doc_.model();
  if (m.mesh.num_faces() == 0 || !view3d.contains(px)) return false;
  return SurfaceQuery(m, camera_.view).over(camera_.to_view_plane(px, view3d));
}

std::vector<std::vector<Eigen::Vector2d>> Controller::seam_lines() const {
  const Model& m = doc_.model();
  std::vector<std::vector<Eigen::Vector2d>> lines;
  for (const Seam& seam : m.pattern.seams) {
    const Patch& patch = m.pattern.patch(seam.sides[0].patch);
    std::vector<Eigen::Vector2d> line;
    for (int32_t i : seam.sides[0].vertices) line.push_back(camera_.project(m.world(patch.vertex3d(i)), view3d));
    lines.push_back(std::move(line));
  }
  return lines;
}

bool Controller::over_seam(const Eigen::Vector2d& px) const {
  // The seam lines first: a few hundred points to project, where the model test projects every vertex
  // (this runs at every mouse move).
  if (doc_.empty() || distance_to_polylines(px, seam_lines()) > kSeamGrabPixels) return false;
  return !over_model(px);
}

std::vector<Viewport> layout_thumbnails(const Viewport& view3d, size_t n) {
  std::vector<Viewport> out;
  if (n == 0) return out;
  const int margin = 10;
  const int side = std::max(32, std::min({200, view3d.height / 3, (view3d.width - margin) / static_cast<int>(n) - margin}));
  for (size_t i = 0; i < n; ++i) {
    const int x = view3d.x + view3d.width - static_cast<int>(n - i) * (side + margin);
    out.push_back({x, view3d.y + margin, side, side});
  }
  return out;
}

std::vector<size_t> shown_candidates(const std::vector<CandidateView>& offered) {
  std::vector<size_t> shown;
  for (size_t i = 0; i < offered.size(); ++i)
    if (!offered[i].finished || offered[i].usable) shown.push_back(i);
  return shown;
}

bool Controller::click_thumbnail(const Eigen::Vector2d& px) {
  const auto offered = session_.candidates();
  const auto shown = shown_candidates(offered);
  const auto boxes = layout_thumbnails(view3d, shown.size());
  for (size_t k = 0; k < boxes.size(); ++k) {
    if (!boxes[k].contains(px)) continue;
    const CandidateView& c = offered[shown[k]];
    if (session_.choose(shown[k])) {
      status_ = "part: keeping the " + c.label + " one" + (c.finished ? "." : " (inflating...)");
    } else {
      // It was refused after this frame's thumbnails were drawn.
      status_ = "part: the " + c.label + " suggestion cannot be kept: " + c.message;
    }
    return true;
  }
  return false;
}

void Controller::finish_stroke(const std::vector<Eigen::Vector2d>& stroke) {
  if (session_.offering()) {
    status_ = "Choose one of the two parts first (click its picture), or press Esc for neither.";
    return;
  }
  std::vector<bool> on(stroke.size());
  if (!doc_.empty()) {
    // The engine's query, as an operation replayed from the design file asks it: one projection for the
    // whole stroke.
    const SurfaceQuery hits(doc_.model(), camera_.view);
    for (size_t i = 0; i < stroke.size(); ++i)
      on[i] = view3d.contains(stroke[i]) && hits.over(camera_.to_view_plane(stroke[i], view3d));
  }
  const bool empty = doc_.empty() && !session_.busy();
  // A drag that starts on the background near a seam line pulls that seam (paper, section 2.1 "Pull"):
  // the design records where it was grabbed and every cursor position after.
  if (!stroke.empty() && !doc_.empty() && registry_.contains("pull") && over_seam(stroke.front())) {
    finish_pull(stroke);
    return;
  }
  const Gesture g = classify_stroke(stroke, on, empty);
  last_gesture = g.kind;
  if (g.kind == GestureKind::None) {
    status_ = g.why;
    return;
  }
  if (!gesture_available(g.kind, registry_)) {
    status_ = std::string(gesture_name(g.kind)) + ": this operation is not available yet";
    return;
  }
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : stroke) {
    const Eigen::Vector2d xy = camera_.to_view_plane(p, view3d);
    pts.push_back({xy.x(), xy.y()});
  }
  nlohmann::json op = {{"op", gesture_name(g.kind)}, {"stroke", pts}};
  if (camera_.view.yaw_deg != 0.0 || camera_.view.pitch_deg != 0.0)
    op["view"] = {{"yaw", camera_.view.yaw_deg}, {"pitch", camera_.view.pitch_deg}};
  if (g.kind == GestureKind::Part) {
    // Both readings of the stroke at once (paper, Figure 4); the design records the one kept.
    nlohmann::json fat = op, thin = op;
    fat["kind"] = "fat";
    thin["kind"] = "thin";
    session_.offer({std::move(fat), std::move(thin)});
    status_.clear();  // the status line shows the offer's state
    return;
  }
  session_.submit(std::move(op));
  status_ = std::string(gesture_name(g.kind)) + ": inflating...";
}

void Controller::finish_pull(const std::vector<Eigen::Vector2d>& stroke, bool live) {
  last_gesture = GestureKind::Pull;
  if (stroke.size() < 2) {
    status_ = "pull: drag the seam to pull it";
    return;
  }
  const Eigen::Vector2d grab = camera_.to_view_plane(stroke.front(), view3d);
  nlohmann::json drag = nlohmann::json::array();
  for (size_t i = 1; i < stroke.size(); ++i) {
    const Eigen::Vector2d xy = camera_.to_view_plane(stroke[i], view3d);
    drag.push_back({xy.x(), xy.y()});
  }
  nlohmann::json op = {{"op", "pull"}, {"grab", {grab.x(), grab.y()}}, {"drag", drag}};
  if (camera_.view.yaw_deg != 0.0 || camera_.view.pitch_deg != 0.0)
    op["view"] = {{"yaw", camera_.view.yaw_deg}, {"pitch", camera_.view.pitch_deg}};
  session_.submit(std::move(op), live);
  status_ = "pull: settling...";
}

// Undo or redo while an operation runs takes back that operation (and what is queued) instead: true
// when there was one to cancel. Finished results are committed first, so they can be undone.
bool Controller::cancel_running() {
  if (!session_.busy() && !session_.offering()) return false;
  session_.poll();
  const bool offered = session_.offering(), running = session_.busy() || offered;
  session_.cancel_all();
  if (running) status_ = offered ? "Took neither part." : "Cancelled.";
  return running;
}

void Controller::undo() {
  if (!cancel_running()) status_ = doc_.undo() ? "Undone." : "Nothing to undo.";
}

void Controller::redo() {
  if (!cancel_running()) status_ = doc_.redo() ? "Redone." : "Nothing to redo.";
}

bool Controller::save(const std::filesystem::path& path) {
  try {
    doc_.save(path);
    doc_.path = path;
    doc_.dirty = false;
    status_ = "Saved " + path.string() + ".";
    return true;
  } catch (const std::exception& e) {
    status_ = e.what();
    return false;
  }
}

std::string image_path(const std::string& typed) {
  if (typed.empty()) return typed;
  std::error_code ec;
  const auto abs = std::filesystem::absolute(typed, ec);
  return ec ? typed : abs.lexically_normal().string();
}

bool Controller::set_texture(size_t index, const std::string& path) {
  const auto& patches = doc_.model().pattern.patches;
  if (index >= patches.size()) {
    status_ = "texture: there is no piece " + std::to_string(index + 1);
    return false;
  }
  doc_.set_texture(patches[index].id, path.empty() ? std::string() : image_path(path));
  status_ = path.empty() ? "Texture removed." : "Texture " + path + " on piece " + std::to_string(index + 1) + ".";
  return true;
}

void Controller::handle(const InputEvent& e) {
  using T = InputEvent::Type;
  switch (e.type) {
    case T::Down:
      if (!view3d.contains(e.pos)) return;
      last_ = e.pos;
      if (e.button == MouseButton::Left) {
        if (session_.offering() && click_thumbnail(e.pos)) return;
        stroke_.assign(1, e.pos);
        if (!session_.offering() && !doc_.empty() && registry_.contains("pull") && over_seam(e.pos)) {
          // A pull: the model follows the cursor while the mouse moves (Session::drag_to).
          drag_ = Drag::Pull;
          session_.drag_start(camera_.to_view_plane(e.pos, view3d), camera_.view);
          status_ = "pull: drag the seam; release to keep it";
          return;
        }
        drag_ = Drag::Stroke;
      } else if (e.button == MouseButton::Middle || (e.mods & kModShift)) {
        drag_ = Drag::Pan;
      } else {
        drag_ = Drag::Orbit;
      }
      return;
    case T::Move: {
      const Eigen::Vector2d d = e.pos - last_;
      last_ = e.pos;
      if (drag_ == Drag::Stroke) {
        if ((e.pos - stroke_.back()).norm() >= 2.0) stroke_.push_back(e.pos);
      } else if (drag_ == Drag::Pull) {
        if ((e.pos - stroke_.back()).norm() >= 2.0) {
          stroke_.push_back(e.pos);
          session_.drag_to(camera_.to_view_plane(e.pos, view3d));
        }
      } else if (drag_ == Drag::Orbit) {
        camera_.orbit(d.x(), d.y());
      } else if (drag_ == Drag::Pan) {
        camera_.pan(d.x(), d.y());
      }
      return;
    }
    case T::Up:
      if (drag_ == Drag::Pull) {
        if ((e.pos - stroke_.back()).norm() > 0.0) stroke_.push_back(e.pos);
        const auto s = std::move(stroke_);
        stroke_.clear();
        drag_ = Drag::None;
        session_.drag_end();
        finish_pull(s, true);
        return;
      }
      if (drag_ == Drag::Stroke) {
        if ((e.pos - stroke_.back()).norm() > 0.0) stroke_.push_back(e.pos);
        const auto s = std::move(stroke_);
        stroke_.clear();
        drag_ = Drag::None;
        finish_stroke(s);
      }
      drag_ = Drag::None;
      return;
    case T::Scroll:
      if (view3d.contains(e.pos)) camera_.zoom(std::pow(1.15, e.scroll), e.pos, view3d);
      return;
    case T::Key: {
      const bool ctrl = e.mods & kModCtrl, shift = e.mods & kModShift;
      if (ctrl && e.key == 'Z') shift ? redo() : undo();
      else if (ctrl && e.key == 'Y') redo();
      else if (ctrl && e.key == 'S') {
        if (doc_.path.empty()) status_ = "Choose a file name in the toolbar's Save box first.";
        else save(doc_.path);
      } else if (e.key == kKeyEscape) {
        if (session_.busy() || session_.offering()) {
          status_ = session_.offering() ? "Took neither part." : "Cancelled.";
          session_.cancel_all();
        }
        stroke_.clear();
        drag_ = Drag::None;
      } else if (e.key == kKeyF1 || (!ctrl && e.key == 'H')) {
        show_help = !show_help;
      } else if (!ctrl && e.key >= '0' && e.key <= '3') {
        subdivision = e.key - '0';
      } else if (!ctrl && e.key == 'C') {
        connectors = !connectors;
      } else if (!ctrl && e.key == 'P') {
        show_pages = !show_pages;
      } else if (!ctrl && e.key == 'F') {
        camera_.frame(doc_.model(), view3d);
      }
      return;
    }
  }
}

}  // namespace plushie::designer
