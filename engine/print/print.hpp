#pragma once
// The printable pattern: what a user needs to cut and sew the toy from real fabric (docs/ops/print.md).
//
//   Model --plan_sewing--> SewingPlan (order, stuffing opening, time)
//         --build_pieces--> Piece per patch (sewing line, cut line offset by the allowance with Clipper,
//                           seam numbers, notches at matching arc lengths, darts, grain line, opening)
//         --layout_pieces-> Layout (pages of a paper size: packed pieces, tiled large pieces, test square)
//         --render_*-----> PDF (pages + sewing guide), SVG and PNG (the sheet), PNG of one page: all drawn by
//                           the same cairo code (render.cpp).
// Piece coordinates are the patch's own (u, v) in cm, v up; page coordinates are cm from the page's
// top-left corner, y down (as printed).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/marks.hpp"
#include "engine/core/model.hpp"
#include "engine/geom/polyline.hpp"

namespace plushie::print {

enum class PageSize { A4, Letter };
enum class Units { Cm, Inch };

struct PageFormat {
  std::string name;
  double width = 0, height = 0;  // cm
};
PageFormat page_format(PageSize size);

// A piece placed by hand (design file "print.positions"): the top-left corner of its cut line's box on a
// page, after turning it by `rotation` degrees counter-clockwise (0, 90, 180 or 270).
struct ManualPosition {
  int32_t patch = 0;
  int page = 0;  // 0-based
  double x = 0, y = 0;
  int rotation = 0;
};

struct PrintOptions {
  PageSize page = PageSize::A4;
  Units units = Units::Cm;        // of the labels (lengths, sewing guide); drawings are always 1:1
  double allowance = 0.7;         // cm between the sewing line and the cut line
  double margin = 1.0;            // cm at each page edge that printers may not reach: kept empty
  double gap = 0.5;               // cm between two pieces on a page
  double notch_spacing = 5.0;     // cm between notches along a seam
  double tile_overlap = 2.0;      // cm that two neighbouring tiles of a large piece share
  bool connectors = false;        // lines between the two sides of each seam on the sheet (Figure 8)
  std::vector<ManualPosition> positions;
};
// Limits for the options above, so that a hostile file cannot ask for a kilometre of allowance.
inline constexpr double kMaxAllowance = 5.0;
inline constexpr int kMaxPages = 500;

// Reads the optional "print" object of a design file over `base`; InputError with the JSON path.
PrintOptions read_print_options(const nlohmann::json& j, const std::string& path, PrintOptions base = {});
std::string format_length(double cm, Units units);  // "12.3 cm" or "4.84 in"

// ---- sewing plan ----
struct SewingStep {
  int32_t seam_id = 0;
  SeamKind kind = SeamKind::Seam;
  bool attaches = false;            // joins two parts (after every part is closed)
  std::array<int32_t, 2> patches{};  // patch ids of side 0 and side 1
  double length = 0;                // cm, the mean of the two sides
  bool opening = false;             // the stuffing opening is on this seam: sewn last
  // The base of a thin part: left open to turn and stuff the part, closed as the part is sewn on by hand
  // along its mark on the body (after the body is stuffed and closed).
  bool base = false;
  std::string part;                 // the part this step closes (side 0's)
};
struct SewingPlan {
  std::vector<SewingStep> steps;  // in sewing order
  int32_t opening_seam = -1;      // -1 when the pattern has no seam to leave open
  std::array<double, 2> opening{0, 0};  // the open stretch as fractions of the seam's arc length
  double opening_length = 0;            // cm
  int pieces = 0;
  int darts = 0;
  double seam_length = 0;  // cm, sum of the sewn steps' lengths (not the thin parts' bases)
  double attach_length = 0;  // cm, the thin parts' bases, sewn on by hand
  double minutes = 0;      // estimate, see estimate_minutes
};
SewingPlan plan_sewing(const Model& model);
// Hand sewing time: 5 + 4 per piece + 2 per dart + seam_cm / 1.5 + 15 (turn and stuff) + opening_cm / 1.0
// + attach_cm / 1.0 (the thin parts sewn on by hand).
double estimate_minutes(int pieces, int darts, double seam_cm, double opening_cm, double attach_cm = 0.0);
// The guide as lines of at most 88 characters (its PDF page and sewing-guide.txt).
std::vector<std::string> sewing_guide_lines(const SewingPlan& plan, const Pattern& pattern, Units units);
std::vector<std::string> sewing_guide_lines_unwrapped(const SewingPlan& plan, const Pattern& pattern, Units units);
std::string sewing_guide_json(const SewingPlan& plan, const Pattern& pattern);

// ---- pieces ----
struct Notch {
  Eigen::Vector2d at, outward;  // on the sewing line; unit normal pointing out of the piece
};
struct SideMark {
  int32_t seam_id = 0;
  int side = 0;
  SeamKind kind = SeamKind::Seam;
  Polyline2 path;               // the side's sewing line in sewing order
  double length = 0;            // cm
  std::vector<double> notch_arc;  // arc length of each notch from the side's first vertex, cm
  std::vector<Notch> notches;
  Eigen::Vector2d label_at{0, 0};  // where the seam number is written, inside the piece
};
struct Piece {
  int32_t patch_id = 0;
  std::string name;
  int cut_count = 1;
  std::vector<Polyline2> sewing;  // boundary loops: the outer one counter-clockwise first, then holes
  std::vector<Polyline2> cut;     // the cut line: the sewing loops offset outward by the allowance
  std::vector<SideMark> sides;
  std::vector<Eigen::Vector2d> dart_tips;
  std::vector<Polyline2> openings;  // stretches of sewing line left open for stuffing
  struct AttachMark {
    std::string part;
    Polyline2 points;
  };
  std::vector<AttachMark> marks;    // where a thin part is sewn on by hand (engine/core/marks.hpp)
  Eigen::Vector2d label_at{0, 0};
  std::array<Eigen::Vector2d, 2> grain{};  // grain-line arrow, tail to head (along the fabric's v axis)
  Eigen::AlignedBox2d cut_box() const;
};
// marks: the model's attachment marks (attachment_marks), drawn on the pieces they name.
std::vector<Piece> build_pieces(const Pattern& pattern, const SewingPlan& plan, const PrintOptions& options,
                                const std::vector<Mark>& marks = {});
// The point inside the loops (outer first, then holes), on a 41 x 41 grid over their box, farthest from
// the outline and with the most `room` (a further limit on the distance, cm; none when empty); nothing
// when no point has more than `least`. Where labels and the grain line go.
std::optional<Eigen::Vector2d> roomiest_point(const std::vector<Polyline2>& loops,
                                              const std::function<double(const Eigen::Vector2d&)>& room = {},
                                              double least = 0.0);
// The sewing loops offset by `distance` cm (outward for the outer loop, into the holes), with round joins
// (Clipper). Counter-clockwise outer loops, clockwise holes.
std::vector<Polyline2> offset_loops(const std::vector<Polyline2>& loops, double distance);

// ---- layout ----
struct Placement {
  int piece = 0;
  int rotation = 0;         // degrees counter-clockwise, a multiple of 90
  Eigen::Vector2d offset;   // page position of the turned cut box's top-left corner
  bool manual = false;
  std::optional<Eigen::AlignedBox2d> clip;  // tiles: only this page rectangle is drawn
};
struct Tile {
  int piece = 0, row = 0, col = 0, rows = 1, cols = 1;
  Eigen::AlignedBox2d window;     // the page rectangle that shows this tile's part of the piece
  double step_x = 0, step_y = 0;  // poster distance between neighbouring tiles' origins, cm
};
struct Page {
  std::vector<Placement> items;
  std::optional<Tile> tile;
  // 10 cm x 10 cm. On tiled pages the page map is drawn inside it; it lies on empty paper or wholly
  // inside the piece's sewing line, never across a cut or sewing line.
  Eigen::AlignedBox2d test_square;
};
struct Layout {
  PageFormat format;
  Eigen::AlignedBox2d printable;    // the page less its margins
  Eigen::AlignedBox2d content;      // the printable area below the header: where pieces and tiles go
  Eigen::AlignedBox2d text_area;    // the content above the test square's band (sewing guide pages)
  Eigen::AlignedBox2d test_square;  // the test square of packed and guide pages: the bottom-left corner
  std::vector<Page> pages;
};
Layout layout_pieces(const std::vector<Piece>& pieces, const PrintOptions& options);
// Where a piece point lands on the page of a placement (before any clip).
Eigen::Vector2d to_page(const Piece& piece, const Placement& placement, const Eigen::Vector2d& uv);
// The same map made once for a placement, for callers that map many points (to_page finds the piece's
// turned box each time: over every point of its cut line).
class PageMap {
 public:
  PageMap(const Piece& piece, const Placement& placement);
  Eigen::Vector2d operator()(const Eigen::Vector2d& uv) const;

 private:
  Eigen::Matrix2d turn_;
  Eigen::Vector2d corner_;  // the turned cut box's (min x, max y)
  Eigen::Vector2d offset_;
};
// The piece's cut box on the page.
Eigen::AlignedBox2d placed_box(const Piece& piece, const Placement& placement);

// ---- the whole job and its outputs ----
struct PrintJob {
  std::string title;
  PrintOptions options;
  SewingPlan plan;
  std::vector<Piece> pieces;
  Layout layout;
  std::vector<std::string> guide;  // the sewing guide's lines (its PDF pages and sewing-guide.txt)
  std::string guide_json;          // sewing-guide.json
};
PrintJob make_print_job(const Model& model, const PrintOptions& options, std::string title);

std::string render_pdf(const PrintJob& job);                     // every page, then the sewing guide
std::string render_sheet_svg(const PrintJob& job);               // all pieces on one 1:1 sheet, in cm
std::string render_sheet_png(const PrintJob& job, double dpi);
std::string render_page_png(const PrintJob& job, int page, double dpi);
// Every printable output by file name: pattern.pdf, pattern.svg, pattern.png, sewing-guide.txt/.json.
std::vector<std::pair<std::string, std::string>> printable_files(const PrintJob& job);

}  // namespace plushie::print
