// The 2D view: the pieces in a row with seam numbers and connectors, or the printable pages as
// pattern.pdf will print them, a piece dropped there becoming a manual print position; the splitter.
#include "frontends/glfw/view2d.hpp"

#include <algorithm>
#include <cmath>

#include "frontends/designer/pages.hpp"

namespace plushie::gui {

using namespace designer;

// Pages mode: which page a view point is on, in page cm (y down).
static std::pair<int, Eigen::Vector2d> page_point(const App& a, const Viewport& vp, ImVec2 px) {
  const double W = a.print_job->layout.format.width, gap = 2.0;
  const Eigen::Vector2d q(a.view2d_center.x() + (px.x - vp.x - 0.5 * vp.width) / a.view2d_scale,
                          a.view2d_center.y() + (px.y - vp.y - 0.5 * vp.height) / a.view2d_scale);
  const int page = static_cast<int>(std::floor(q.x() / (W + gap)));
  return {page, Eigen::Vector2d(q.x() - page * (W + gap), q.y())};
}

// Pages mode: the placed piece under a click, to be dragged (a tiled piece cannot be).
static void pick_placement(App& a, const Viewport& vp, ImVec2 px) {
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
static void drop_placement(App& a) {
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
static void draw_pages(App& a, const Viewport& vp, ImDrawList* dl) {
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
  auto from_screen = [&](size_t pi, ImVec2 px) {
    const Eigen::Vector2d q(a.view2d_center.x() + (px.x - (vp.x + 0.5 * vp.width)) / a.view2d_scale,
                            a.view2d_center.y() - (px.y - (vp.y + 0.5 * vp.height)) / a.view2d_scale);
    return Eigen::Vector2d(q - (pi < a.piece_offset.size() ? a.piece_offset[pi] : Eigen::Vector2d::Zero()));
  };
  for (size_t pi = 0; pi < patches.size(); ++pi) {
    const Patch& p = patches[pi];
    const designer::PieceShape& shape = shapes[pi];
    const float* c = patch_colour(pi);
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
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Left) && !a.session.offering()) {
      // Near a piece's outline (8 px): pull that edge (pattern-pull), the model following live; inside
      // a piece: move it.
      a.pulling_piece = -1;
      for (size_t pi = 0; pi < patches.size() && a.pulling_piece < 0; ++pi)
        for (const auto& loop : shapes[pi].loops)
          for (size_t k = 0; k < loop.size() && a.pulling_piece < 0; ++k) {
            const ImVec2 u = to_screen(pi, loop[k]), v = to_screen(pi, loop[(k + 1) % loop.size()]);
            const Eigen::Vector2d e(v.x - u.x, v.y - u.y), w(io.MousePos.x - u.x, io.MousePos.y - u.y);
            const double t = e.squaredNorm() > 0 ? std::clamp(w.dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
            if ((w - t * e).norm() <= 8.0) a.pulling_piece = int(pi);
          }
      if (a.pulling_piece >= 0) {
        const Eigen::Vector2d grab = from_screen(size_t(a.pulling_piece), io.MousePos);
        a.pull_uv.assign(1, grab);
        a.session.drag_start_pattern(patches[size_t(a.pulling_piece)].id, grab);
        a.ctl.set_status("pattern-pull: drag the edge; release to keep it");
      }
    }
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Left) && a.pulling_piece < 0) {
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
  if (a.pulling_piece >= 0) {
    const ImGuiIO& io = ImGui::GetIO();
    if (a.pulling_piece >= int(patches.size())) {
      a.session.drag_end();  // the pattern changed meanwhile
      a.pulling_piece = -1;
    } else if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      const Eigen::Vector2d uv = from_screen(size_t(a.pulling_piece), io.MousePos);
      if ((uv - a.pull_uv.back()).norm() * a.view2d_scale >= 2.0) {
        a.pull_uv.push_back(uv);
        a.session.drag_to(uv);
      }
    } else {
      a.session.drag_end();
      if (a.pull_uv.size() >= 2) {
        nlohmann::json drag = nlohmann::json::array();
        for (size_t k = 1; k < a.pull_uv.size(); ++k) drag.push_back({a.pull_uv[k].x(), a.pull_uv[k].y()});
        a.session.submit({{"op", "pattern-pull"}, {"patch", patches[size_t(a.pulling_piece)].id},
                          {"grab", {a.pull_uv.front().x(), a.pull_uv.front().y()}}, {"drag", drag}}, true);
        a.ctl.set_status("pattern-pull: settling...");
      }
      a.pulling_piece = -1;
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

}  // namespace plushie::gui
