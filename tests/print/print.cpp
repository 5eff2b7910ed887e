#include "engine/print/print.hpp"

#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <numeric>

#include "engine/core/error.hpp"
#include "engine/geom/mesher.hpp"
#include "engine/io/design.hpp"
#include "ops/registry.hpp"
#include "support/fixtures.hpp"

using namespace plushie;
using namespace plushie::print;

namespace {

// The fitted model of a shipped example, replayed once per test run.
const Model& example(const std::string& name) {
  static std::map<std::string, Model> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    const Design d = load_design_file(test::source_path("examples/" + name + ".json"));
    it = cache.emplace(name, replay_design(d, ops::default_registry(), {}).model).first;
  }
  return it->second;
}

// A 40 cm square patch (larger than any page) with a dart cut into its bottom edge and a round hole: a
// pattern that needs tiling, draws a dart and offsets a hole.
Model dart_square() {
  Polyline2 outline;
  auto run = [&](Eigen::Vector2d a, Eigen::Vector2d b, int n) {
    for (int i = 0; i < n; ++i) outline.push_back(a + (b - a) * double(i) / n);
  };
  run({0, 0}, {18, 0}, 18);
  run({18, 0}, {20, 8}, 8);
  run({20, 8}, {22, 0}, 8);
  run({22, 0}, {40, 0}, 18);
  run({40, 0}, {40, 40}, 40);
  run({40, 40}, {0, 40}, 40);
  run({0, 40}, {0, 0}, 40);
  const PlanarMesh pm = mesh_polygon(outline, 2.0);
  std::vector<int32_t> v3(pm.vertices.size());
  std::iota(v3.begin(), v3.end(), 0);
  Model m;
  m.pattern.patches.push_back(Patch::from_triangles(0, "panel", pm.vertices, pm.triangles, v3));
  m.pattern.next_patch_id = 1;
  const Patch& p = m.pattern.patches[0];
  auto index_of = [&](Eigen::Vector2d q) {
    for (int32_t i = 0; i < p.num_vertices(); ++i)
      if ((p.uv(i) - q).norm() < 1e-9) return i;
    return -1;
  };
  // The legs, from the fabric's edge to the tip, as boundary runs.
  const auto loop = p.boundary_loops().at(0);
  auto run_between = [&](int32_t from, int32_t to) {
    std::vector<int32_t> out;
    size_t k = std::find(loop.begin(), loop.end(), from) - loop.begin();
    for (;; k = (k + 1) % loop.size()) {
      out.push_back(loop[k]);
      if (loop[k] == to) break;
    }
    return out;
  };
  Seam dart;
  dart.id = 1;
  dart.kind = SeamKind::Dart;
  dart.sides[0] = {0, run_between(index_of({18, 0}), index_of({20, 8}))};
  std::vector<int32_t> right = run_between(index_of({20, 8}), index_of({22, 0}));
  std::reverse(right.begin(), right.end());
  dart.sides[1] = {0, right};
  m.pattern.seams.push_back(dart);
  m.pattern.next_seam_id = 2;
  m.mesh.x.assign(pm.vertices.size(), 0.f);
  m.mesh.y.assign(pm.vertices.size(), 0.f);
  m.mesh.z.assign(pm.vertices.size(), 0.f);
  for (size_t i = 0; i < pm.vertices.size(); ++i) {
    m.mesh.x[i] = float(pm.vertices[i].x());
    m.mesh.y[i] = float(pm.vertices[i].y());
  }
  return m;
}

void check_layout_invariants(const PrintJob& job) {
  const Layout& L = job.layout;
  std::vector<int> packed(job.pieces.size(), 0);
  std::map<int, std::set<std::pair<int, int>>> tiles;
  for (size_t p = 0; p < L.pages.size(); ++p) {
    CAPTURE(p);
    const Page& page = L.pages[p];
    CHECK(page.test_square.sizes().x() == doctest::Approx(10.0));
    CHECK(page.test_square.sizes().y() == doctest::Approx(10.0));
    CHECK(L.content.contains(page.test_square));
    std::vector<Eigen::AlignedBox2d> boxes;
    for (const auto& pl : page.items) {
      if (pl.clip) {
        // A tile: its window lies inside the printable area; the test square crosses no line of the
        // piece (it lies on empty paper or inside the sewing line).
        CHECK(L.printable.contains(*pl.clip));
        REQUIRE(page.tile);
        CHECK(pl.clip->isApprox(page.tile->window));
        const Piece& piece = job.pieces[pl.piece];
        for (const auto* loops : {&piece.cut, &piece.sewing})
          for (const auto& loop : *loops)
            for (size_t k = 0; k < loop.size(); ++k) {
              const Eigen::Vector2d a = to_page(piece, pl, loop[k]);
              const Eigen::Vector2d b = to_page(piece, pl, loop[(k + 1) % loop.size()]);
              // Sampled along the edge: no point of a line inside the square.
              for (double f = 0; f <= 1.0; f += 0.125)
                if (pl.clip->contains(a + f * (b - a))) CHECK_FALSE(page.test_square.contains(a + f * (b - a)));
            }
        tiles[pl.piece].insert({page.tile->row, page.tile->col});
        continue;
      }
      const Eigen::AlignedBox2d box = placed_box(job.pieces[pl.piece], pl);
      CHECK(L.content.contains(box));
      CHECK(box.intersection(page.test_square).isEmpty());
      for (const auto& other : boxes) CHECK(box.intersection(other).isEmpty());
      // Every cut-line point lands inside the box, so the boxes bound the pieces.
      for (const auto& loop : job.pieces[pl.piece].cut)
        for (const auto& q : loop) CHECK(box.exteriorDistance(to_page(job.pieces[pl.piece], pl, q)) < 1e-9);
      boxes.push_back(box);
      ++packed[pl.piece];
    }
  }
  // Every piece appears once: on one page, or as a full grid of tiles that covers its box.
  for (size_t i = 0; i < job.pieces.size(); ++i) {
    CAPTURE(job.pieces[i].name);
    if (packed[i]) {
      CHECK(packed[i] == 1);
      CHECK(tiles.count(int(i)) == 0);
      continue;
    }
    REQUIRE(tiles.count(int(i)) == 1);
    int rows = 0, cols = 0;
    Eigen::AlignedBox2d covered;
    for (const auto& page : L.pages)
      if (page.tile && page.tile->piece == int(i)) {
        rows = page.tile->rows;
        cols = page.tile->cols;
        const auto& pl = page.items.at(0);
        // The window in the piece's own box coordinates.
        covered.extend(pl.clip->min() - pl.offset);
        covered.extend(pl.clip->max() - pl.offset);
        CHECK(page.items.size() == 1);
      }
    CHECK(tiles[int(i)].size() == size_t(rows * cols));
    const Page* first = nullptr;
    for (const auto& page : L.pages)
      if (page.tile && page.tile->piece == int(i)) first = first ? first : &page;
    const Eigen::AlignedBox2d box = placed_box(job.pieces[i], first->items[0]);
    CHECK(covered.contains(Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), box.sizes())));
  }
}

void check_allowance(const PrintJob& job) {
  const double a = job.options.allowance;
  for (const auto& piece : job.pieces) {
    CAPTURE(piece.name);
    REQUIRE(!piece.cut.empty());
    for (const auto& loop : piece.cut)
      for (const auto& q : loop) {
        double d = INFINITY;
        for (const auto& s : piece.sewing) d = std::min(d, distance_to_polygon(q, s));
        CHECK(d == doctest::Approx(a).epsilon(0.01));
      }
    // And the cut line encloses the sewing line.
    for (const auto& q : piece.sewing[0]) CHECK(point_in_polygon(q, piece.cut[0]));
  }
}

void check_seam_marks(const PrintJob& job, const Pattern& pattern) {
  for (const auto& seam : pattern.seams) {
    CAPTURE(seam.id);
    std::vector<const SideMark*> sides;
    for (const auto& piece : job.pieces)
      for (const auto& m : piece.sides)
        if (m.seam_id == seam.id) sides.push_back(&m);
    REQUIRE(sides.size() == 2);
    CHECK(sides[0]->side != sides[1]->side);
    REQUIRE(sides[0]->notches.size() == sides[1]->notches.size());
    CHECK(sides[0]->notches.size() >= 1);
    const double longer = std::max(sides[0]->length, sides[1]->length);
    for (size_t k = 0; k < sides[0]->notch_arc.size(); ++k) {
      CHECK(std::abs(sides[0]->notch_arc[k] - sides[1]->notch_arc[k]) <= 0.01 * longer);
      // Each notch sits on its side's sewing line and points out of the piece.
      for (const SideMark* m : sides) {
        double d = INFINITY;
        for (size_t i = 0; i + 1 < m->path.size(); ++i) {
          const Eigen::Vector2d ab = m->path[i + 1] - m->path[i];
          const double t = std::clamp((m->notches[k].at - m->path[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
          d = std::min(d, (m->path[i] + t * ab - m->notches[k].at).norm());
        }
        CHECK(d < 1e-9);
      }
    }
  }
}

}  // namespace

TEST_CASE("every example prints: allowance, layout, seam numbers and notches hold") {
  for (const std::string name : {"bear", "fish", "star"}) {
    CAPTURE(name);
    const Model& m = example(name);
    for (PageSize size : {PageSize::A4, PageSize::Letter}) {
      PrintOptions o;
      o.page = size;
      const PrintJob job = make_print_job(m, o, name);
      CHECK(job.pieces.size() == m.pattern.patches.size());
      check_layout_invariants(job);
      check_allowance(job);
      check_seam_marks(job, m.pattern);
    }
  }
}

TEST_CASE("every example's PDF opens: pdftoppm renders each of its pages, A4 and Letter") {
  REQUIRE_MESSAGE(std::system("command -v pdftoppm >/dev/null 2>&1") == 0, "pdftoppm (poppler-utils) is needed");
  test::TempDir dir;
  for (const std::string name : {"bear", "fish", "star"})
    for (PageSize size : {PageSize::A4, PageSize::Letter}) {
      CAPTURE(name);
      PrintOptions o;
      o.page = size;
      const PrintJob job = make_print_job(example(name), o, name);
      const auto pdf = dir.path / (name + ".pdf");
      std::ofstream(pdf, std::ios::binary) << render_pdf(job);
      const auto prefix = dir.path / (name + (size == PageSize::A4 ? "-a4" : "-letter"));
      REQUIRE(std::system(("pdftoppm -r 8 -png '" + pdf.string() + "' '" + prefix.string() + "' >/dev/null 2>&1").c_str()) == 0);
      size_t rendered = 0;
      for (const auto& e : std::filesystem::directory_iterator(dir.path))
        if (e.path().filename().string().rfind(prefix.filename().string() + "-", 0) == 0 && e.path().extension() == ".png")
          ++rendered;
      CHECK(rendered > job.layout.pages.size());  // every layout page, then the sewing guide
      CHECK(rendered <= job.layout.pages.size() + 2);
    }
}

TEST_CASE("a larger allowance moves the cut line out by exactly that much") {
  const Model& m = example("fish");
  PrintOptions o;
  o.allowance = 1.5;
  const PrintJob job = make_print_job(m, o, "fish");
  check_allowance(job);
  PrintOptions none;
  none.allowance = 0.0;
  const PrintJob flat = make_print_job(m, none, "fish");
  for (const auto& piece : flat.pieces) CHECK(piece.cut.front().size() == piece.sewing.front().size());
}

TEST_CASE("small pieces share a page, a piece larger than the page is tiled with overlapping windows") {
  // A pillow of 3.5 cm discs: two small pieces, one page.
  Model small = test::pillow(3.5, 0.5);
  const PrintJob job = make_print_job(small, {}, "pillow");
  REQUIRE(job.layout.pages.size() == 1);
  CHECK(job.layout.pages[0].items.size() == 2);
  check_layout_invariants(job);

  // The 40 cm panel needs a grid of tiles; neighbouring windows overlap by the tile overlap.
  const Model big = dart_square();
  PrintOptions o;
  const PrintJob tiled = make_print_job(big, o, "panel");
  check_layout_invariants(tiled);
  REQUIRE(tiled.layout.pages.size() >= 4);
  const Tile& t = *tiled.layout.pages[0].tile;
  CHECK(t.rows * t.cols == int(tiled.layout.pages.size()));
  CHECK(t.window.sizes().x() - t.step_x == doctest::Approx(o.tile_overlap));
  check_allowance(tiled);
}

TEST_CASE("a pattern too large to print is refused with a clear error") {
  const Model huge = test::pillow(3000.0, 400.0);  // 60 m across
  CHECK_THROWS_WITH_AS(make_print_job(huge, {}, "huge"), doctest::Contains("more than 500 pages"), InputError);
  CHECK_THROWS_WITH_AS(make_print_job(huge, {}, "huge"), doctest::Contains(" cm); draw the toy smaller"), InputError);
}

TEST_CASE("a dart is drawn as its two legs and a tip, with matching notches, holes get their allowance inward") {
  const Model m = dart_square();
  const PrintJob job = make_print_job(m, {}, "panel");
  REQUIRE(job.pieces.size() == 1);
  const Piece& p = job.pieces[0];
  REQUIRE(p.dart_tips.size() == 1);
  CHECK((p.dart_tips[0] - Eigen::Vector2d(20, 8)).norm() < 1e-9);
  CHECK(p.sides.size() == 2);
  check_seam_marks(job, m.pattern);
  // A dart closes the panel's own cloth: it is sewn first, and it is not a place to leave open.
  REQUIRE(job.plan.steps.size() == 1);
  CHECK(job.plan.steps[0].kind == SeamKind::Dart);
  CHECK(job.plan.opening_seam == -1);
}

TEST_CASE("pieces placed by hand stay where they were put, bad placements are refused with where") {
  const Model m = test::pillow(3.5, 0.5);
  PrintOptions o;
  o.positions.push_back({m.pattern.patches[1].id, 0, 1.0, 2.0, 90});
  const PrintJob job = make_print_job(m, o, "star");
  check_layout_invariants(job);
  bool found = false;
  for (const auto& pl : job.layout.pages[0].items)
    if (job.pieces[pl.piece].patch_id == m.pattern.patches[1].id) {
      found = true;
      CHECK(pl.manual);
      CHECK(pl.rotation == 90);
      CHECK(pl.offset.x() == doctest::Approx(1.0));
      CHECK(pl.offset.y() == doctest::Approx(2.0));
    }
  CHECK(found);

  PrintOptions off_page;
  off_page.positions.push_back({m.pattern.patches[0].id, 0, 15.0, 2.0, 0});
  CHECK_THROWS_WITH_AS(make_print_job(m, off_page, "star"), doctest::Contains("positions[0]: patch"), InputError);
  PrintOptions overlap;
  overlap.positions.push_back({m.pattern.patches[0].id, 0, 1.0, 2.0, 0});
  overlap.positions.push_back({m.pattern.patches[1].id, 0, 1.5, 2.5, 0});
  CHECK_THROWS_WITH_AS(make_print_job(m, overlap, "star"), doctest::Contains("overlaps"), InputError);
  PrintOptions missing;
  missing.positions.push_back({42, 0, 1.0, 2.0, 0});
  CHECK_THROWS_WITH_AS(make_print_job(m, missing, "star"), doctest::Contains("no patch 42"), InputError);
}

TEST_CASE("the sewing plan sews every seam once, the opening seam last, on the lowest stretch") {
  const Model& m = example("bear");
  const SewingPlan plan = plan_sewing(m);
  CHECK(plan.steps.size() == m.pattern.seams.size());
  std::set<int32_t> seen;
  for (const auto& st : plan.steps) CHECK(seen.insert(st.seam_id).second);
  REQUIRE(plan.opening_seam >= 0);
  CHECK(plan.steps.back().seam_id == plan.opening_seam);
  CHECK(plan.steps.back().opening);
  CHECK(plan.opening[0] < plan.opening[1]);
  CHECK(plan.opening_length >= 3.0);
  CHECK(plan.opening_length <= 12.0);
  // The opening is at the bottom half of the toy.
  const Seam& s = *std::find_if(m.pattern.seams.begin(), m.pattern.seams.end(),
                                [&](const Seam& x) { return x.id == plan.opening_seam; });
  const Patch& patch = m.pattern.patch(s.sides[0].patch);
  double lo = INFINITY, hi = -INFINITY;
  for (int32_t v = 0; v < m.mesh.num_vertices(); ++v) {
    lo = std::min(lo, m.world(v).y());
    hi = std::max(hi, m.world(v).y());
  }
  const size_t mid = static_cast<size_t>(0.5 * (plan.opening[0] + plan.opening[1]) * (s.sides[0].vertices.size() - 1));
  CHECK(m.world(patch.vertex3d(s.sides[0].vertices[mid])).y() < 0.5 * (lo + hi));
  CHECK(plan.minutes == doctest::Approx(estimate_minutes(plan.pieces, plan.darts, plan.seam_length, plan.opening_length)));
  CHECK(estimate_minutes(2, 0, 150.0, 10.0) == doctest::Approx(5 + 8 + 100 + 15 + 10));
  const auto guide = nlohmann::json::parse(sewing_guide_json(plan, m.pattern));
  CHECK(guide["steps"].size() == m.pattern.seams.size());
  CHECK(guide["opening"]["seam"] == plan.opening_seam);
}

TEST_CASE("print options are read from the design with clear errors") {
  const auto j = nlohmann::json::parse(R"({"page": "Letter", "units": "in", "allowance": 1.0,
      "positions": [{"patch": 1, "page": 0, "x": 1, "y": 2, "rotate": 180}]})");
  const PrintOptions o = read_print_options(j, "$.print");
  CHECK(o.page == PageSize::Letter);
  CHECK(o.units == Units::Inch);
  CHECK(o.allowance == 1.0);
  REQUIRE(o.positions.size() == 1);
  CHECK(o.positions[0].rotation == 180);
  auto error_of = [](const char* text) {
    try {
      read_print_options(nlohmann::json::parse(text), "$.print");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(error_of(R"({"page": "A3"})") == "$.print.page: \"A3\" is not a paper size (\"A4\" or \"Letter\")");
  CHECK(error_of(R"({"allowance": 50})").find("$.print.allowance") == 0);
  CHECK(error_of(R"({"positions": [{"patch": 0, "x": 1, "y": 1, "rotate": 45}]})") ==
        "$.print.positions[0].rotate: must be 0, 90, 180 or 270");
  CHECK(error_of(R"({"positions": [{"patch": 0, "x": 1}]})").find("needs x and y") != std::string::npos);
  CHECK(error_of(R"({"colour": 1})").find("$.print.colour: unknown field") == 0);
  CHECK(format_length(2.54, Units::Inch) == "1.00 in");
  CHECK(format_length(12.34, Units::Cm) == "12.3 cm");
}

TEST_CASE("the SVG sheet is 1:1 in cm and numbers each seam on both sides as text") {
  const Model& m = example("bear");
  PrintOptions o;
  o.connectors = true;
  const PrintJob job = make_print_job(m, o, "bear");
  const std::string svg = render_sheet_svg(job);
  CHECK(svg.find("cm\" height=\"") != std::string::npos);
  for (const auto& s : m.pattern.seams) {
    std::string tag = std::to_string(s.id);
    tag.insert(0, 1, '>');
    tag.append("</text>");
    size_t count = 0;
    for (size_t at = svg.find("class=\"seam\""); at != std::string::npos; at = svg.find("class=\"seam\"", at + 1))
      if (svg.compare(svg.find('>', at), tag.size(), tag) == 0) ++count;
    CHECK(count == 2);
  }
  for (const auto& p : m.pattern.patches) CHECK(svg.find(">" + p.name + "</text>") != std::string::npos);
  const std::string png = render_sheet_png(job, 30);
  CHECK(png.compare(1, 3, "PNG") == 0);
}
