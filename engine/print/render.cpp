// Drawing the printable pattern with cairo: one set of drawing routines for the PDF pages, the SVG sheet
// and the PNGs. The only cairo unit. Everything is drawn in cm; the surface's base matrix maps cm to its
// device units (points for PDF, pixels for PNG, cm for SVG). In SVG, text is written as <text> elements
// (searchable, selectable) instead of cairo's glyph outlines, at the same places.
#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "engine/print/print.hpp"

namespace plushie::print {

namespace {

constexpr double kPointsPerCm = 72.0 / 2.54;

cairo_status_t append_to_string(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

struct Rgb {
  double r, g, b;
};
constexpr Rgb kInk{0, 0, 0}, kSewing{0.15, 0.3, 0.75}, kSeamNumber{0.75, 0.05, 0.05}, kFabric{1.0, 0.97, 0.92},
    kOpening{0.9, 0.35, 0.0}, kGuide{0.45, 0.45, 0.45}, kConnector{0.2, 0.6, 0.3};

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

enum class Anchor { Start, Middle, End };

class Painter {
 public:
  Painter(cairo_t* cr, bool svg_text) : cr_(cr), svg_text_(svg_text) { cairo_get_matrix(cr_, &base_); }

  cairo_t* cr() const { return cr_; }
  void reset() { cairo_set_matrix(cr_, &base_); }

  void colour(Rgb c) { cairo_set_source_rgb(cr_, c.r, c.g, c.b); }

  void polyline(const Polyline2& pts, bool closed) {
    if (pts.empty()) return;
    cairo_move_to(cr_, pts[0].x(), pts[0].y());
    for (size_t i = 1; i < pts.size(); ++i) cairo_line_to(cr_, pts[i].x(), pts[i].y());
    if (closed) cairo_close_path(cr_);
  }
  void line(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    cairo_move_to(cr_, a.x(), a.y());
    cairo_line_to(cr_, b.x(), b.y());
  }
  void stroke(double width_cm, Rgb c, double dash = 0) {
    colour(c);
    cairo_set_line_width(cr_, width_cm);
    if (dash > 0) {
      const double d[2] = {dash, 0.6 * dash};
      cairo_set_dash(cr_, d, 2, 0);
    } else {
      cairo_set_dash(cr_, nullptr, 0, 0);
    }
    cairo_stroke(cr_);
    cairo_set_dash(cr_, nullptr, 0, 0);
  }

  // Text, upright on the page, at a point given in the current user space.
  void text(const Eigen::Vector2d& at, double size_cm, const std::string& s, Anchor anchor, Rgb c, bool bold = false,
            const char* css_class = "label") {
    double x = at.x(), y = at.y();
    cairo_user_to_device(cr_, &x, &y);
    cairo_save(cr_);
    cairo_set_matrix(cr_, &base_);
    cairo_device_to_user(cr_, &x, &y);
    if (svg_text_) {
      // Base user space is cm in the SVG sheet; record and write later.
      texts_ << "<text class=\"" << css_class << "\" x=\"" << x << "\" y=\"" << y << "\" font-size=\"" << size_cm
             << "\" font-family=\"sans-serif\"" << (bold ? " font-weight=\"bold\"" : "") << " text-anchor=\""
             << (anchor == Anchor::Start ? "start" : anchor == Anchor::Middle ? "middle" : "end")
             << "\" dominant-baseline=\"middle\" fill=\"rgb(" << int(c.r * 255) << ',' << int(c.g * 255) << ','
             << int(c.b * 255) << ")\">" << xml_escape(s) << "</text>\n";
    } else {
      cairo_select_font_face(cr_, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                             bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
      cairo_set_font_size(cr_, size_cm);
      cairo_text_extents_t ext;
      cairo_text_extents(cr_, s.c_str(), &ext);
      const double dx = anchor == Anchor::Start ? 0 : anchor == Anchor::Middle ? -0.5 * ext.x_advance : -ext.x_advance;
      colour(c);
      cairo_move_to(cr_, x + dx, y + 0.35 * size_cm);
      cairo_show_text(cr_, s.c_str());
      cairo_new_path(cr_);
    }
    cairo_restore(cr_);
  }

  std::string svg_texts() const { return texts_.str(); }

 private:
  cairo_t* cr_;
  bool svg_text_;
  cairo_matrix_t base_;
  std::ostringstream texts_;
};

// Sets the user space to the piece's own (u, v) coordinates on the page.
void enter_piece(Painter& P, const Piece& piece, const Placement& pl) {
  const Eigen::Vector2d o = to_page(piece, pl, {0, 0});
  const Eigen::Vector2d ex = to_page(piece, pl, {1, 0}) - o, ey = to_page(piece, pl, {0, 1}) - o;
  cairo_matrix_t m;
  cairo_matrix_init(&m, ex.x(), ex.y(), ey.x(), ey.y(), o.x(), o.y());
  P.reset();
  cairo_transform(P.cr(), &m);
}

void arrow_head(Painter& P, const Eigen::Vector2d& tip, const Eigen::Vector2d& from, double size) {
  Eigen::Vector2d d = tip - from;
  if (d.norm() <= 0) return;
  d.normalize();
  const Eigen::Vector2d n(-d.y(), d.x());
  P.line(tip, tip - size * d + 0.5 * size * n);
  P.line(tip, tip - size * d - 0.5 * size * n);
}

// Where the piece's name goes on a tile: the inside point of the piece, within the tile's window, farthest
// from both the outline and the window's edges. Nothing when the window shows no roomy inside part.
std::optional<Eigen::Vector2d> label_spot_in_clip(const Piece& piece, const Placement& pl,
                                                  const Eigen::AlignedBox2d& avoid) {
  const Eigen::AlignedBox2d& clip = *pl.clip;
  const PageMap to(piece, pl);
  const auto room = [&](const Eigen::Vector2d& uv) -> double {
    const Eigen::Vector2d q = to(uv);
    if (!clip.contains(q) || avoid.exteriorDistance(q) < 3.0) return -INFINITY;
    return std::min({q.x() - clip.min().x(), clip.max().x() - q.x(), q.y() - clip.min().y(), clip.max().y() - q.y()});
  };
  return roomiest_point(piece.sewing, room, 1.5);  // the name and the "cut" lines need about 1.5 cm around
}

// `page_square`: the page's test square, which labels keep clear of (null on the sheet).
void draw_piece(Painter& P, const Piece& piece, const Placement& pl, const PrintOptions& o,
                const Eigen::AlignedBox2d* page_square) {
  const bool labels_inside_clip = page_square != nullptr;
  cairo_t* cr = P.cr();
  cairo_save(cr);
  P.reset();
  if (pl.clip) {
    cairo_rectangle(cr, pl.clip->min().x(), pl.clip->min().y(), pl.clip->sizes().x(), pl.clip->sizes().y());
    cairo_clip(cr);
  }
  enter_piece(P, piece, pl);
  // Fabric and cut line.
  for (const auto& loop : piece.cut) P.polyline(loop, true);
  cairo_set_fill_rule(cr, CAIRO_FILL_RULE_EVEN_ODD);
  P.colour(kFabric);
  cairo_fill_preserve(cr);
  P.stroke(0.04, kInk);
  // Sewing line, dashed (when there is an allowance; otherwise the cut line is the sewing line).
  if (o.allowance > 0) {
    for (const auto& loop : piece.sewing) P.polyline(loop, true);
    P.stroke(0.025, kSewing, 0.3);
  }
  // Notches: ticks from the sewing line across the allowance.
  const double tick = o.allowance > 0 ? o.allowance : 0.4;
  for (const auto& side : piece.sides)
    for (const auto& n : side.notches) P.line(n.at - 0.25 * tick * n.outward, n.at + tick * n.outward);
  P.stroke(0.04, kInk);
  // Darts: the legs are on the sewing line; a circle marks the tip, a fold line runs down the middle.
  for (const auto& tip : piece.dart_tips) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, tip.x(), tip.y(), 0.15, 0, 2 * M_PI);
  }
  P.stroke(0.03, kSeamNumber);
  // Stuffing opening: a heavy line over the sewing line with bars at its ends.
  for (const auto& op : piece.openings) {
    P.polyline(op, false);
    P.stroke(0.12, kOpening);
    for (const auto& end : {op.front(), op.back()}) {
      cairo_new_sub_path(cr);
      cairo_arc(cr, end.x(), end.y(), 0.18, 0, 2 * M_PI);
    }
    P.stroke(0.05, kOpening);
  }
  // Where a thin part is sewn on: a dotted line with bars across its ends.
  for (const auto& m : piece.marks) {
    P.polyline(m.points, false);
    P.stroke(0.05, kSeamNumber, 0.12);
    for (size_t k : {size_t(0), m.points.size() - 1}) {
      const Eigen::Vector2d t = (m.points[k == 0 ? 1 : k] - m.points[k == 0 ? 0 : k - 1]).normalized();
      const Eigen::Vector2d across(-t.y(), t.x());
      P.line(m.points[k] - 0.3 * across, m.points[k] + 0.3 * across);
    }
    P.stroke(0.05, kSeamNumber);
  }
  // Grain line.
  P.line(piece.grain[0], piece.grain[1]);
  arrow_head(P, piece.grain[1], piece.grain[0], 0.5);
  arrow_head(P, piece.grain[0], piece.grain[1], 0.5);
  P.stroke(0.03, kGuide);

  // Labels, upright.
  auto visible = [&](const Eigen::Vector2d& uv) {
    if (!labels_inside_clip) return true;
    const Eigen::Vector2d q = to_page(piece, pl, uv);
    if (page_square->exteriorDistance(q) < 0.5) return false;
    return !pl.clip || pl.clip->contains(q);
  };
  std::optional<Eigen::Vector2d> label = piece.label_at;
  if (pl.clip && labels_inside_clip) label = label_spot_in_clip(piece, pl, *page_square);
  if (label) {
    const Eigen::Vector2d down_uv = [&] {
      // Upright text: the piece direction that points down the page, whatever the piece's turn.
      const Eigen::Vector2d o0 = to_page(piece, pl, {0, 0});
      const Eigen::Vector2d ex = to_page(piece, pl, {1, 0}) - o0, ey = to_page(piece, pl, {0, 1}) - o0;
      Eigen::Matrix2d a;
      a << ex, ey;
      return Eigen::Vector2d(a.inverse() * Eigen::Vector2d(0, 1));
    }();
    P.text(*label, 0.6, piece.name, Anchor::Middle, kInk, true, "patch");
    P.text(*label + 0.8 * down_uv, 0.4, "cut " + std::to_string(piece.cut_count) + ", not mirrored", Anchor::Middle, kInk);
    P.text(*label + 1.4 * down_uv, 0.35, "printed side on the fabric's right side", Anchor::Middle, kGuide);
  }
  for (const auto& side : piece.sides)
    if (visible(side.label_at))
      P.text(side.label_at, 0.55, std::to_string(side.seam_id), Anchor::Middle, kSeamNumber, true, "seam");
  for (const auto& m : piece.marks) {
    const Eigen::Vector2d mid = m.points[m.points.size() / 2];
    const Eigen::Vector2d towards = (piece.label_at - mid).normalized();
    if (visible(mid + 0.9 * towards))
      P.text(mid + 0.9 * towards, 0.4, "sew " + m.part + " on here", Anchor::Middle, kSeamNumber, true, "mark");
  }
  for (const auto& op : piece.openings) {
    const Eigen::Vector2d mid = op[op.size() / 2];
    const Eigen::Vector2d towards = (piece.label_at - mid).normalized();
    if (visible(mid + 1.6 * towards)) P.text(mid + 1.6 * towards, 0.4, "opening", Anchor::Middle, kOpening, true, "opening");
  }
  cairo_restore(cr);
}

void draw_frame(Painter& P, const PrintJob& job, int page_number, int page_count, const std::string& heading,
                const Eigen::AlignedBox2d& sq, bool map_inside) {
  const Layout& L = job.layout;
  cairo_t* cr = P.cr();
  P.reset();
  const Eigen::Vector2d top = L.printable.min();
  P.text(top + Eigen::Vector2d(0, 0.35), 0.42, job.title + ": " + heading, Anchor::Start, kInk, true);
  P.text(Eigen::Vector2d(L.printable.max().x(), top.y() + 0.35), 0.36,
         "page " + std::to_string(page_number) + " of " + std::to_string(page_count) + " - print at 100%, " + L.format.name,
         Anchor::End, kGuide);
  // The test square (a tile page's map goes inside it, below its title).
  cairo_rectangle(cr, sq.min().x(), sq.min().y(), sq.sizes().x(), sq.sizes().y());
  cairo_set_source_rgb(cr, 0.93, 0.96, 1.0);
  cairo_fill_preserve(cr);
  P.stroke(0.03, kInk);
  const Eigen::Vector2d title_at = map_inside ? Eigen::Vector2d(sq.center().x(), sq.min().y() + 0.7) : sq.center();
  P.text(title_at, 0.45, "10 cm test square", Anchor::Middle, kGuide);
  P.text(title_at + Eigen::Vector2d(0, 0.6), 0.3, "measure it: 10 cm on each side", Anchor::Middle, kGuide);
}

void draw_tile_marks(Painter& P, const PrintJob& job, const Page& page) {
  const Tile& t = *page.tile;
  const Piece& piece = job.pieces[t.piece];
  cairo_t* cr = P.cr();
  P.reset();
  const Eigen::AlignedBox2d& C = t.window;
  const double ov_x = C.sizes().x() - t.step_x, ov_y = C.sizes().y() - t.step_y;
  // Page position of a poster point (poster = the whole piece box; this tile's window starts at col*step).
  auto page_x = [&](double X) { return C.min().x() + X - t.col * t.step_x; };
  auto page_y = [&](double Y) { return C.min().y() + Y - t.row * t.step_y; };
  auto crosshair = [&](double x, double y) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, x, y, 0.3, 0, 2 * M_PI);
    P.line({x - 0.5, y}, {x + 0.5, y});
    P.line({x, y - 0.5}, {x, y + 0.5});
  };
  // Each boundary between neighbouring tiles sits in the middle of their shared strip; both tiles draw it,
  // with crosshairs at the same poster positions every 4 cm, so that they can be laid over each other.
  for (int c : {t.col, t.col + 1}) {
    if (c == 0 || c >= t.cols) continue;
    const double x = page_x(c * t.step_x + 0.5 * ov_x);
    P.line({x, C.min().y()}, {x, C.max().y()});
    P.stroke(0.02, kConnector, 0.4);
    const double Y0 = t.row * t.step_y;
    for (double Y = std::ceil(Y0 / 4.0) * 4.0 + 2.0; page_y(Y) < C.max().y(); Y += 4.0) crosshair(x, page_y(Y));
    P.stroke(0.025, kConnector);
  }
  for (int r : {t.row, t.row + 1}) {
    if (r == 0 || r >= t.rows) continue;
    const double y = page_y(r * t.step_y + 0.5 * ov_y);
    P.line({C.min().x(), y}, {C.max().x(), y});
    P.stroke(0.02, kConnector, 0.4);
    const double X0 = t.col * t.step_x;
    for (double X = std::ceil(X0 / 4.0) * 4.0 + 2.0; page_x(X) < C.max().x(); X += 4.0) crosshair(page_x(X), y);
    P.stroke(0.025, kConnector);
  }
  // The page map, inside the test square: the grid of tiles, this one filled.
  const Eigen::AlignedBox2d& sq = page.test_square;
  const Eigen::Vector2d area_min = sq.min() + Eigen::Vector2d(1.0, 2.0);
  const Eigen::Vector2d area = sq.sizes() - Eigen::Vector2d(2.0, 4.2);
  const double cell = std::min(area.x() / t.cols, area.y() / t.rows);
  const Eigen::Vector2d grid_min = area_min + 0.5 * (area - Eigen::Vector2d(cell * t.cols, cell * t.rows));
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) {
      cairo_rectangle(cr, grid_min.x() + c * cell, grid_min.y() + r * cell, cell * 0.92, cell * 0.92);
      if (r == t.row && c == t.col) {
        cairo_set_source_rgb(cr, 0.75, 0.88, 0.75);
        cairo_fill_preserve(cr);
      }
      P.stroke(0.02, kInk);
    }
  const Eigen::Vector2d below(sq.center().x(), sq.max().y() - 1.7);
  P.text(below, 0.35, piece.name + ": row " + std::to_string(t.row + 1) + " of " + std::to_string(t.rows) + ", column " +
                          std::to_string(t.col + 1) + " of " + std::to_string(t.cols), Anchor::Middle, kInk, true);
  P.text(below + Eigen::Vector2d(0, 0.55), 0.28, "trim one page on a green line, lay it over", Anchor::Middle, kGuide);
  P.text(below + Eigen::Vector2d(0, 1.0), 0.28, "its neighbour, crosshairs on crosshairs", Anchor::Middle, kGuide);
}

std::vector<std::vector<std::string>> guide_pages(const PrintJob& job) {
  const std::vector<std::string>& lines = job.guide;
  const double line_h = 0.62;
  const int per_page = std::max(1, static_cast<int>((job.layout.text_area.sizes().y() - 0.5) / line_h));
  std::vector<std::vector<std::string>> pages;
  for (size_t i = 0; i < lines.size(); i += per_page)
    pages.emplace_back(lines.begin() + i, lines.begin() + std::min(lines.size(), i + per_page));
  if (pages.empty()) pages.emplace_back();
  return pages;
}

void draw_guide_page(Painter& P, const PrintJob& job, const std::vector<std::string>& lines) {
  P.reset();
  Eigen::Vector2d at = job.layout.text_area.min() + Eigen::Vector2d(0, 0.5);
  for (const auto& l : lines) {
    const bool heading = &l == &lines.front() && l == "How to sew it";
    P.text(at, heading ? 0.6 : 0.38, l, Anchor::Start, kInk, heading);
    at.y() += 0.62;
  }
}

// The sheet: every piece side by side at 1:1, unturned, with the connectors of Figure 8 when asked.
struct Sheet {
  double width = 0, height = 0;
  std::vector<Placement> items;
};
Sheet sheet_of(const PrintJob& job) {
  Sheet s;
  const double margin = 1.5;
  double x = margin, h = 0;
  for (size_t i = 0; i < job.pieces.size(); ++i) {
    const Eigen::Vector2d size = job.pieces[i].cut_box().sizes();
    s.items.push_back({static_cast<int>(i), 0, Eigen::Vector2d(x, margin + 1.0), false, std::nullopt});
    x += size.x() + margin;
    h = std::max(h, size.y());
  }
  s.width = std::max(x, 2 * margin);
  s.height = h + 2 * margin + 1.0;
  return s;
}

void draw_sheet(Painter& P, const PrintJob& job, const Sheet& sheet) {
  P.reset();
  P.text({1.5, 1.0}, 0.5, job.title + " - pattern at 1:1 (actual size); seam allowance " + format_length(job.options.allowance, job.options.units),
         Anchor::Start, kInk, true, "title");
  for (const auto& pl : sheet.items) draw_piece(P, job.pieces[pl.piece], pl, job.options, nullptr);
  if (!job.options.connectors) return;
  // Connectors: a line from each seam's number on one side to the same number on the other.
  P.reset();
  auto label_on_sheet = [&](int32_t seam, int side) -> std::optional<Eigen::Vector2d> {
    for (const auto& pl : sheet.items)
      for (const auto& m : job.pieces[pl.piece].sides)
        if (m.seam_id == seam && m.side == side) return to_page(job.pieces[pl.piece], pl, m.label_at);
    return std::nullopt;
  };
  for (const auto& st : job.plan.steps) {
    auto a = label_on_sheet(st.seam_id, 0), b = label_on_sheet(st.seam_id, 1);
    if (a && b) P.line(*a, *b);
  }
  P.stroke(0.03, kConnector, 0.25);
}

void draw_pdf_page(Painter& P, const PrintJob& job, size_t index, int total) {
  const Page& page = job.layout.pages[index];
  std::string heading = "pattern pieces";
  if (page.tile) heading = "tiled piece " + job.pieces[page.tile->piece].name;
  for (const auto& pl : page.items) draw_piece(P, job.pieces[pl.piece], pl, job.options, &page.test_square);
  draw_frame(P, job, static_cast<int>(index) + 1, total, heading, page.test_square, page.tile.has_value());
  if (page.tile) draw_tile_marks(P, job, page);
}

void check(cairo_status_t status, const char* what) {
  if (status != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(std::string("cairo: ") + what + ": " + cairo_status_to_string(status));
}

}  // namespace

PrintJob make_print_job(const Model& model, const PrintOptions& options, std::string title) {
  PrintJob job;
  job.title = std::move(title);
  job.options = options;
  job.plan = plan_sewing(model);
  job.pieces = build_pieces(model.pattern, job.plan, options, attachment_marks(model));
  job.layout = layout_pieces(job.pieces, options);
  job.guide = sewing_guide_lines(job.plan, model.pattern, options.units);
  job.guide_json = sewing_guide_json(job.plan, model.pattern);
  return job;
}

std::string render_pdf(const PrintJob& job) {
  std::string out;
  const PageFormat& f = job.layout.format;
  cairo_surface_t* surface =
      cairo_pdf_surface_create_for_stream(append_to_string, &out, f.width * kPointsPerCm, f.height * kPointsPerCm);
  cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_TITLE, job.title.c_str());
  cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_CREATOR, "plushie");
  cairo_t* cr = cairo_create(surface);
  cairo_scale(cr, kPointsPerCm, kPointsPerCm);
  {
    Painter P(cr, false);
    const auto guide = guide_pages(job);
    const int total = static_cast<int>(job.layout.pages.size() + guide.size());
    for (size_t i = 0; i < job.layout.pages.size(); ++i) {
      draw_pdf_page(P, job, i, total);
      cairo_show_page(cr);
    }
    for (size_t g = 0; g < guide.size(); ++g) {
      draw_frame(P, job, static_cast<int>(job.layout.pages.size() + g) + 1, total, "sewing guide", job.layout.test_square,
                 false);
      draw_guide_page(P, job, guide[g]);
      cairo_show_page(cr);
    }
  }
  const cairo_status_t st = cairo_status(cr);
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  const cairo_status_t sst = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  check(st, "drawing the PDF");
  check(sst, "writing the PDF");
  return out;
}

std::string render_sheet_svg(const PrintJob& job) {
  const Sheet sheet = sheet_of(job);
  std::string out;
  cairo_surface_t* surface = cairo_svg_surface_create_for_stream(append_to_string, &out, sheet.width, sheet.height);
  cairo_svg_surface_set_document_unit(surface, CAIRO_SVG_UNIT_CM);  // user units are cm: 1:1 in any viewer
  cairo_t* cr = cairo_create(surface);
  std::string texts;
  {
    Painter P(cr, true);
    draw_sheet(P, job, sheet);
    texts = P.svg_texts();
  }
  const cairo_status_t st = cairo_status(cr);
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  cairo_surface_destroy(surface);
  check(st, "drawing the SVG");
  const size_t end = out.rfind("</svg>");
  if (end == std::string::npos) throw std::runtime_error("cairo: the SVG has no end tag");
  out.insert(end, "<title>" + xml_escape(job.title) + ": plushie pattern, 1:1, cm</title>\n" + texts);
  return out;
}

namespace {
std::string render_png(double width_cm, double height_cm, double dpi, const std::function<void(Painter&)>& draw) {
  const double px_per_cm = dpi / 2.54;
  const int w = std::max(1, static_cast<int>(std::ceil(width_cm * px_per_cm)));
  const int h = std::max(1, static_cast<int>(std::ceil(height_cm * px_per_cm)));
  if (static_cast<double>(w) * h > 2.0e8) throw std::runtime_error("the PNG would be larger than 200 megapixels");
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_scale(cr, px_per_cm, px_per_cm);
  {
    Painter P(cr, false);
    draw(P);
  }
  const cairo_status_t st = cairo_status(cr);
  cairo_destroy(cr);
  std::string out;
  const cairo_status_t wst = cairo_surface_write_to_png_stream(surface, append_to_string, &out);
  cairo_surface_destroy(surface);
  check(st, "drawing the PNG");
  check(wst, "writing the PNG");
  return out;
}
}  // namespace

std::string render_sheet_png(const PrintJob& job, double dpi) {
  const Sheet sheet = sheet_of(job);
  return render_png(sheet.width, sheet.height, dpi, [&](Painter& P) { draw_sheet(P, job, sheet); });
}

std::string render_page_png(const PrintJob& job, int page, double dpi) {
  if (page < 0 || page >= static_cast<int>(job.layout.pages.size())) throw std::out_of_range("render_page_png: no such page");
  const int total = static_cast<int>(job.layout.pages.size() + guide_pages(job).size());
  return render_png(job.layout.format.width, job.layout.format.height, dpi,
                    [&](Painter& P) { draw_pdf_page(P, job, static_cast<size_t>(page), total); });
}

std::vector<std::pair<std::string, std::string>> printable_files(const PrintJob& job) {
  std::string guide;
  for (const auto& l : job.guide) guide += l + "\n";
  return {{"pattern.pdf", render_pdf(job)},
          {"pattern.svg", render_sheet_svg(job)},
          {"pattern.png", render_sheet_png(job, 60.0)},
          {"sewing-guide.txt", guide},
          {"sewing-guide.json", job.guide_json}};
}

}  // namespace plushie::print
