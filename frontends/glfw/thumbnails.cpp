// The offer's thumbnails: one framebuffer object per alternative, redrawn when its shape changes.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include "frontends/glfw/thumbnails.hpp"

#include <algorithm>
#include <cstdint>

namespace plushie::gui {

using namespace designer;

Thumbnails::~Thumbnails() {
  for (Slot& s : slots_) release(s);
}

void Thumbnails::release(Slot& s) {
  if (s.fbo) glDeleteFramebuffers(1, &s.fbo);
  if (s.color) glDeleteTextures(1, &s.color);
  if (s.depth) glDeleteRenderbuffers(1, &s.depth);
  s.fbo = s.color = s.depth = 0;
  s.pixels = 0;
  s.requested = s.drawn = ~0ull;
  s.request_serial = 0;
  s.renderer.reset();
  s.surfaces.reset();
}

// The view an op was drawn in (the controller writes "view" only when it is not the front view).
static View view_of(const nlohmann::json& op) {
  View v;
  if (const auto it = op.find("view"); it != op.end()) {
    v.yaw_deg = (*it)["yaw"].get<double>();
    v.pitch_deg = (*it)["pitch"].get<double>();
  }
  return v;
}

// The document's model and the offer's stroke in a square, with a margin: the final part is inside it
// (its silhouette is the stroke), so the framing holds still while the candidates inflate.
static Camera frame_offer(const App& a, const std::vector<CandidateView>& offered, int side) {
  Camera c;
  c.view = a.camera.view;
  Eigen::AlignedBox2d box;
  const Model& m = a.doc.model();
  for (int32_t v = 0; v < m.mesh.num_vertices(); ++v) box.extend(c.view.to_view(m.world(v)).head<2>());
  const nlohmann::json& stroke = offered.front().op["stroke"];
  const View drawn = view_of(offered.front().op);
  // The stroke is in the plane of the view it was drawn in: the part lies near that plane's points.
  for (const auto& p : stroke) {
    const Eigen::Vector3d world = drawn.basis() * Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), 0.0);
    box.extend(c.view.to_view(world).head<2>());
  }
  if (box.isEmpty()) return c;
  c.center = box.center();
  c.cm_per_px = 1.2 * std::max(box.sizes().maxCoeff(), 1e-3) / side;
  return c;
}

void Thumbnails::render(App& a, double fb_scale, bool sync) {
  const auto offered = a.session.candidates();
  if (offered.empty()) {
    for (Slot& s : slots_) release(s);
    framed_ = false;
    return;
  }
  // Every thumbnail is the same square: its side from the layout of those shown.
  const auto boxes = layout_thumbnails(a.ctl.view3d, std::max<size_t>(1, shown_candidates(offered).size()));
  if (!framed_) {
    camera_ = frame_offer(a, offered, boxes.front().width);
    framed_ = true;
  }
  camera_.view = a.camera.view;  // turning the main view turns the thumbnails with it
  const Viewport square{0, 0, boxes.front().width, boxes.front().width};
  GLint previous = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &previous);
  for (size_t i = 0; i < std::min(offered.size(), slots_.size()); ++i) {
    Slot& s = slots_[i];
    const CandidateView& c = offered[i];
    const int pixels = std::max(1, static_cast<int>(boxes.front().width * fb_scale));
    if (s.pixels != pixels) {
      release(s);
      s.pixels = pixels;
      glGenTextures(1, &s.color);
      glBindTexture(GL_TEXTURE_2D, s.color);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, pixels, pixels, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glGenRenderbuffers(1, &s.depth);
      glBindRenderbuffer(GL_RENDERBUFFER, s.depth);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, pixels, pixels);
      glGenFramebuffers(1, &s.fbo);
      glBindFramebuffer(GL_FRAMEBUFFER, s.fbo);
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, s.color, 0);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, s.depth);
      s.renderer = std::make_unique<Renderer>();
      std::string error;
      const bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
      glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
      if (!complete || !s.renderer->init(error)) {
        a.ctl.set_status("the suggestions cannot be drawn: " + (error.empty() ? std::string("no framebuffer") : error));
        release(s);
        s.pixels = pixels;  // not tried again every frame
        continue;
      }
      s.surfaces = std::make_unique<SurfaceWorker>();
    }
    if (!s.fbo) continue;
    if (c.shape && c.shape->serial != s.requested) {
      SurfaceRequest r;
      r.mesh = std::shared_ptr<const SimMesh>(c.shape, &c.shape->mesh);
      r.origin = c.shape->origin;
      r.level = std::min(a.ctl.subdivision, 1);
      r.doc_revision = ~0ull;
      const float rgb[4] = {0.95f, 0.72f, 0.55f, 1.0f};  // the live shape's colour: no pattern yet
      r.face_rgb.resize(4 * static_cast<size_t>(c.shape->mesh.num_faces()));
      for (size_t k = 0; k < r.face_rgb.size(); ++k) r.face_rgb[k] = rgb[k % 4];
      s.requested = c.shape->serial;
      s.request_serial = s.surfaces->request(std::move(r));
    }
    if (sync && s.request_serial) s.surfaces->wait(s.request_serial);
    const auto shown = s.surfaces->latest();
    glBindFramebuffer(GL_FRAMEBUFFER, s.fbo);
    glViewport(0, 0, pixels, pixels);
    glClearColor(1.0f, 1.0f, 1.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (shown) {
      const bool upload = shown->serial != s.drawn;
      s.drawn = shown->serial;
      s.renderer->draw_surface(*shown, camera_.clip_matrix(square), camera_.view.basis().transpose().cast<float>(), upload);
    }
  }
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
}

void Thumbnails::overlay(App& a) const {
  const auto offered = a.session.candidates();
  if (offered.empty()) return;
  const auto shown = shown_candidates(offered);
  const auto boxes = layout_thumbnails(a.ctl.view3d, shown.size());
  ImDrawList* fg = ImGui::GetForegroundDrawList();
  // The stroke stays on the model while the user chooses.
  const nlohmann::json& op = offered.front().op;
  const View drawn = view_of(op);
  std::vector<ImVec2> line;
  for (const auto& p : op["stroke"]) {
    const Eigen::Vector2d at = a.camera.project(drawn.basis() * Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), 0.0), a.ctl.view3d);
    line.emplace_back(float(at.x()), float(at.y()));
  }
  fg->AddPolyline(line.data(), int(line.size()), IM_COL32(40, 40, 40, 160), 0, 2.0f);
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  for (size_t k = 0; k < shown.size(); ++k) {
    const size_t i = shown[k];
    if (i >= slots_.size()) continue;
    const Viewport& b = boxes[k];
    const CandidateView& c = offered[i];
    const ImVec2 p0(float(b.x), float(b.y)), p1(float(b.x + b.width), float(b.y + b.height));
    fg->AddRectFilled(p0, p1, IM_COL32(255, 255, 255, 255));
    // The framebuffer's first row is the image's bottom.
    if (slots_[i].color) fg->AddImage(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(slots_[i].color)), p0, p1, ImVec2(0, 1), ImVec2(1, 0));
    const bool hover = b.contains({mouse.x, mouse.y});
    fg->AddRect(p0, p1, hover && c.usable ? IM_COL32(220, 120, 40, 255) : IM_COL32(120, 110, 100, 255), 4.0f, 0,
                hover ? 3.0f : 1.5f);
    const std::string state = c.finished ? "click to keep" : "inflating...";
    fg->AddText(ImVec2(p0.x + 6, p0.y + 4), IM_COL32(60, 50, 40, 255), c.label.c_str());
    fg->AddText(ImVec2(p0.x + 6, p1.y - 18), IM_COL32(90, 80, 70, 255), state.c_str());
  }
}

}  // namespace plushie::gui
