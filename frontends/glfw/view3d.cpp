// The 3D view: a new shape goes to the surface worker (OpenSubdiv, off the window thread), the newest
// surface it made is drawn with the pieces' colours or textures; the sketch and help go on top.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include "frontends/glfw/view3d.hpp"

#include <algorithm>

#include "frontends/glfw/frame_stats.hpp"

namespace plushie::gui {

using namespace designer;

// The help overlay; a gesture whose operation has not landed says so.
static std::string help_text(const OperationRegistry& registry) {
  auto state = [&](GestureKind k) { return gesture_available(k, registry) ? "" : " (not available yet)"; };
  return std::string("Sketch in the 3D view (left):\n") +
         "  closed stroke on the empty canvas   create a model" + state(GestureKind::Create) + "\n" +
         "  stroke across the model             cut" + state(GestureKind::Cut) + "\n" +
         "  stroke from the model to the model  add a part" + state(GestureKind::Part) + "\n" +
         "  drag near a seam, off the model     pull the seam" + state(GestureKind::Pull) + "\n" +
         "Mouse: right drag orbit, middle or shift+right drag pan, wheel zoom\n"
         "2D pattern view (right): left drag moves a piece (near its outline: pulls that edge),\n"
         "  right drag pans, wheel zooms\n"
         "Keys: Ctrl+Z undo, Ctrl+Shift+Z redo, Ctrl+S save, Esc cancel,\n"
         "      0-3 subdivision level, C connector lines, P printable pages in the 2D view,\n"
         "      F frame the model, F1 or H this help";
}

void draw_3d(App& a, const Viewport& vp, int fb_h, double fb_scale, bool sync) {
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
    auto uv = std::make_shared<SurfaceUV>();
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
    SurfaceRequest r;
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
    a.refine_ms = ms_since(t0);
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
  std::vector<TexturedRange> textured;
  if (shown->doc_revision == a.doc.revision() && !shown->uvs.empty()) {
    uint32_t first = 0;
    const uint32_t scale = 1u << (2 * shown->level);
    const auto& patches = doc_model.pattern.patches;
    for (size_t pi = 0; pi < patches.size(); ++pi) {
      const Patch& p = patches[pi];
      const uint32_t count = static_cast<uint32_t>(p.num_triangles()) * scale;
      const unsigned tex = texture_of(a, p.id);
      if (tex) {
        TexturedRange r;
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

void draw_overlays(App& a, const Viewport& vp) {
  ImDrawList* fg = ImGui::GetForegroundDrawList();
  const auto& s = a.ctl.stroke();
  if (s.size() > 1 && !a.ctl.pulling()) {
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
}

}  // namespace plushie::gui
