#include "ops/create/create.hpp"

#include <doctest/doctest.h>
#include <oneapi/tbb/global_control.h>

#include "engine/core/error.hpp"
#include "engine/io/design.hpp"
#include "engine/op/params.hpp"
#include "engine/op/runner.hpp"
#include "ops/registry.hpp"
#include "support/fixtures.hpp"
#include "support/hand_drawn.hpp"
#include "support/skip.hpp"

#include <algorithm>
#include <cstdio>
#include <random>

using namespace plushie;
using plushie::ops::CreateOperation;
using plushie::ops::CreateParams;
using plushie::ops::prepare_silhouette;

namespace {

struct Outcome {
  Model model;
  OpReport report;
};

Outcome create(const Polyline2& stroke, double edge_length = 0.0, View view = {}, CreateParams params = {}) {
  Outcome o;
  o.model.edge_length = edge_length;
  CreateOperation op(stroke, view, params);
  o.report = run_operation(o.model, op, {});
  return o;
}

// Everything docs/interface.md requires of every output, and the model's own invariants.
void check_pattern_invariants(const Model& m) {
  CHECK(m.validity_problem() == "");  // every patch cuttable, seams sewable point by point, a closed mesh
  CHECK(m.mesh.max_stretch() <= 0.03 + 1e-6);
  CHECK(m.pattern.max_seam_mismatch() <= 0.01);
  CHECK(m.mesh.all_finite());
  CHECK(m.mesh.volume() > 0);
}

}  // namespace

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;  // 20k vertices through a whole fit: about 1 s in Release, minutes instrumented
#else
constexpr bool kSanitized = false;
#endif
constexpr const char* kLongFits = "creates at 250k vertices take seconds in Release, an hour instrumented";

TEST_CASE("hand-drawn strokes are cleaned into a closed counter-clockwise silhouette") {
  Polyline2 cw = test::circle(5.0, 50);
  std::reverse(cw.begin(), cw.end());
  cw.push_back(cw[3]);  // overshoot past the start ...
  cw.push_back(cw[4]);
  cw.insert(cw.begin() + 10, cw[10]);  // ... and a resting pen
  const Polyline2 s = prepare_silhouette(cw);
  CHECK(signed_area(s) > 0);
  CHECK(is_simple_polygon(s));
  CHECK(std::abs(signed_area(s)) == doctest::Approx(std::abs(signed_area(test::circle(5.0, 50)))).epsilon(0.05));
  // Corner points only: the last point need not repeat the first.
  CHECK(prepare_silhouette({{0, 0}, {4, 0}, {4, 4}, {0, 4}}).size() == 4);
}

TEST_CASE("a jittery, densely sampled stroke with tiny pen loops still makes a model") {
  std::mt19937 rng(3);
  std::normal_distribution<double> jitter(0.0, 0.05);
  Polyline2 s;
  for (int i = 0; i < 3000; ++i) {
    const double a = 2 * M_PI * i / 3000;
    s.emplace_back(6 * std::cos(a) + jitter(rng), 4 * std::sin(a) + jitter(rng));
  }
  REQUIRE_FALSE(first_self_intersection(s).first == -1);  // the raw stroke does cross itself
  const Outcome o = create(s, 0.5);
  CHECK(o.report.converged);
  check_pattern_invariants(o.model);
}

TEST_CASE("the hand-drawn stroke generator wanders about 0.3% off its shape, unevenly, and overshoots its start") {
  for (const auto& shape : test::hand_drawn_shapes()) {
    CAPTURE(shape.name);
    const Polyline2 raw = test::hand_drawn(shape);
    const Polyline2 clean = test::clean_outline(shape);
    const double size = bounding_box(clean).diagonal().norm();
    const PolygonDistance to_clean(clean);
    double sum = 0;
    for (const auto& p : raw) sum += to_clean.distance(p);
    const double mean = sum / raw.size();
    CHECK(mean > 0.001 * size);
    CHECK(mean < 0.006 * size);
    double shortest = 1e30, longest = 0;
    for (size_t i = 1; i < raw.size(); ++i) {
      const double d = (raw[i] - raw[i - 1]).norm();
      if (d > 0) shortest = std::min(shortest, d);
      longest = std::max(longest, d);
    }
    CHECK(longest > 5 * shortest);                         // uneven spacing
    CHECK(first_self_intersection(raw).first != -1);        // the overshooting end crosses the start
    CHECK(is_simple_polygon(prepare_silhouette(raw)));      // and create's cleaning makes it one loop
  }
}

TEST_CASE("six hand-drawn shapes converge at the default resolution, their rims on the strokes") {
  for (const auto& shape : test::hand_drawn_shapes()) {
    for (unsigned seed : {1u, 2u}) {
      CAPTURE(shape.name);
      CAPTURE(seed);
      test::HandDrawing how;
      how.seed = seed;
      const Polyline2 raw = test::hand_drawn(shape, how);
      const Outcome o = create(raw);
      const double size = bounding_box(prepare_silhouette(raw)).diagonal().norm();
      CHECK(o.report.converged);
      CHECK(o.report.iterations <= 6);  // measured 1 to 4
      CHECK(o.report.error_mean < 0.005 * size);
      CHECK(o.report.error_max < 0.015 * size);
      check_pattern_invariants(o.model);
    }
  }
}

namespace {

// The simulated silhouette (the rim, the seam between front and back) seen in the view, and the model's
// extent along the view direction.
struct Seen {
  Polyline2 rim;
  double thickness = 0.0;
};
Seen seen_in(const Model& m, const View& view) {
  Seen s;
  const Patch& front = m.pattern.patches.front();
  const auto loops = front.boundary_loops();  // a temporary's element would dangle in the range-for
  for (int32_t v : loops.front()) s.rim.push_back(view.to_view(m.world(front.vertex3d(v))).head<2>());
  double lo = INFINITY, hi = -INFINITY;
  for (int32_t v = 0; v < m.mesh.num_vertices(); ++v) {
    const double z = view.to_view(m.world(v)).z();
    lo = std::min(lo, z);
    hi = std::max(hi, z);
  }
  s.thickness = hi - lo;
  return s;
}

// Mean two-way distance between two closed outlines.
double mean_two_way(const Polyline2& a, const Polyline2& b) {
  const PolygonDistance da(a), db(b);
  double sum = 0.0;
  for (const auto& p : a) sum += db.distance(p);
  for (const auto& p : b) sum += da.distance(p);
  return sum / static_cast<double>(a.size() + b.size());
}

// One hand-drawn stroke created at about 2k, 30k and 250k vertices: each converges within the gaps the
// interface asks for, in at most 1.5 x the 2k fit's steps plus the fine level's own check, and all three
// are the same toy: silhouettes within 0.5% of the size of each other, thickness within 1%. (A stuffed
// disc's own discretization error, docs/ops/create.md: its radius 0.8% off the balloon's at 2k, 0.04% at
// 200k; its thickness 0.5% apart between them.)
// Pairs with the 2k model may be given looser bounds where 2k cloth cannot make the fine toy (the bean's
// concave side, below).
void same_toy_at_every_resolution(const std::string& name, double coarse_silhouette = 0.005, double coarse_thickness = 0.01) {
  const auto shapes = test::hand_drawn_shapes();
  const auto shape = *std::find_if(shapes.begin(), shapes.end(), [&](const auto& s) { return s.name == name; });
  const Polyline2 raw = test::hand_drawn(shape);
  const double size = bounding_box(prepare_silhouette(raw)).diagonal().norm();
  std::vector<Seen> seen;
  int coarse_steps = 0;
  for (double vertices : {2000.0, 30000.0, 250000.0}) {
    CAPTURE(vertices);
    const Outcome o = create(raw, test::edge_length_for(raw, vertices));
    CHECK(o.model.mesh.num_vertices() > 0.7 * vertices);
    CHECK(o.model.mesh.num_vertices() < 1.4 * vertices);
    CHECK(o.report.converged);
    CHECK(o.report.error_mean < 0.005 * size);
    CHECK(o.report.error_max < 0.015 * size);
    // The cleaned target stays within the hand's jitter of the stroke as drawn.
    CHECK(o.report.input_error_mean < o.report.error_mean + 0.003 * size);
    if (vertices == 2000.0) coarse_steps = o.report.iterations;
    else CHECK(o.report.iterations <= 1.5 * coarse_steps + 1);
    check_pattern_invariants(o.model);
    seen.push_back(seen_in(o.model, View{}));
  }
  for (size_t i = 0; i < seen.size(); ++i)
    for (size_t j = i + 1; j < seen.size(); ++j) {
      CAPTURE(i);
      CAPTURE(j);
      CHECK(mean_two_way(seen[i].rim, seen[j].rim) < (i == 0 ? coarse_silhouette : 0.005) * size);
      CHECK(std::abs(seen[i].thickness - seen[j].thickness) < (i == 0 ? coarse_thickness : 0.01) * seen[j].thickness);
    }
}

}  // namespace

TEST_CASE("a hand-drawn circle makes the same toy at 2k, 30k and 250k vertices" * PLUSHIE_SKIP_UNLESS(!kSanitized, kLongFits)) {
  same_toy_at_every_resolution("circle");
}
TEST_CASE("a hand-drawn ellipse makes the same toy at 2k, 30k and 250k vertices" * PLUSHIE_SKIP_UNLESS(!kSanitized, kLongFits)) {
  same_toy_at_every_resolution("ellipse");
}
TEST_CASE("a hand-drawn lobed blob makes the same toy at 2k, 30k and 250k vertices" * PLUSHIE_SKIP_UNLESS(!kSanitized, kLongFits)) {
  same_toy_at_every_resolution("blob");
}
TEST_CASE("a hand-drawn peanut (a neck) makes the same toy at 2k, 30k and 250k vertices" * PLUSHIE_SKIP_UNLESS(!kSanitized, kLongFits)) {
  same_toy_at_every_resolution("peanut");
}
TEST_CASE("a hand-drawn bean (a concave side) makes the same toy at 2k, 30k and 250k vertices" * PLUSHIE_SKIP_UNLESS(!kSanitized, kLongFits)) {
  // Its 2k model is 2.6% thinner than the 30k and 250k ones, and its silhouette 0.55% of the size from
  // theirs: the thickness of this outline's toy grows with resolution up to about 30k (8.06 cm at 1k, 8.14
  // at 5k, 8.22 at 10k, 8.30 at 30k and 250k), as coarse inextensible triangles cannot gather the cloth
  // that a concave side compresses (a round pillow's own thickness grows 1.3% from 2k to 200k).
  same_toy_at_every_resolution("bean", 0.006, 0.03);
}
TEST_CASE("a hand-drawn pear makes the same toy at 2k, 30k and 250k vertices" * PLUSHIE_SKIP_UNLESS(!kSanitized, kLongFits)) {
  same_toy_at_every_resolution("pear");
}

TEST_CASE("strokes that are not a silhouette are refused") {
  Polyline2 arc;
  for (int i = 0; i <= 60; ++i) arc.emplace_back(5 * std::cos(M_PI * i / 60.0), 5 * std::sin(M_PI * i / 60.0));
  CHECK_THROWS_WITH_AS(prepare_silhouette(arc), doctest::Contains("not closed"), InputError);
  Polyline2 eight;
  for (int i = 0; i < 80; ++i) {
    const double t = 2 * M_PI * i / 80;
    eight.emplace_back(5 * std::sin(t), 5 * std::sin(t) * std::cos(t));
  }
  // It says where: the figure eight crosses itself at the origin (named within a sample spacing).
  try {
    prepare_silhouette(eight);
    FAIL("a figure eight was accepted");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CAPTURE(what);
    const auto at = what.find("crosses itself near (");
    REQUIRE(at != std::string::npos);
    double x = 99, y = 99;
    REQUIRE(std::sscanf(what.c_str() + at + std::string("crosses itself near (").size(), "%lf, %lf", &x, &y) == 2);
    CHECK(std::hypot(x, y) < 0.5);
  }
  // A line drawn back and forth over itself is a line, not a crossing loop.
  CHECK_THROWS_WITH_AS(prepare_silhouette({{0, 0}, {4, 2}, {8, 4}, {4, 2}, {0.5, 0.25}}), doctest::Contains("is a line"),
                       InputError);
  CHECK_THROWS_WITH_AS(prepare_silhouette({{0, 0}, {1, 1}}), doctest::Contains("fewer than three"), InputError);
  CHECK_THROWS_WITH_AS(prepare_silhouette({{0, 0}, {0, 0}, {0, 0}, {0, 0}}), doctest::Contains("too small"), InputError);
  CHECK_THROWS_WITH_AS(prepare_silhouette({{0, 0}, {5, 0}, {10, 0.001}, {5, 0.0005}}), doctest::Contains("no area"),
                       InputError);
}

TEST_CASE("a stray sample far off the line (a tablet glitch) is dropped, a sharp corner is kept") {
  Polyline2 stroke = test::circle(5.0, 120);
  stroke[40] = 30.0 * stroke[40];  // one sample 150 cm out, its neighbours on the circle
  const Polyline2 clean = prepare_silhouette(stroke);
  CHECK(bounding_box(clean).diagonal().norm() < 15.0);
  CHECK(clean.size() == 119);
  // A polygon given by its corners keeps them all, however sharp.
  const Polyline2 thin_triangle{{0, 0}, {10, 0}, {5, 0.5}};
  CHECK(prepare_silhouette(thin_triangle).size() == 3);
}

TEST_CASE("a part much narrower than an edge is refused with where it is, not meshed for minutes") {
  // A 10 cm square with a drawn spike 0.02 cm wide and 8 cm long on its right side.
  Polyline2 stroke;
  for (int i = 0; i <= 20; ++i) stroke.emplace_back(0.5 * i, 0.0);
  for (int i = 1; i <= 9; ++i) stroke.emplace_back(10.0, 0.5 * i);
  for (int i = 0; i <= 16; ++i) stroke.emplace_back(10.0 + 0.5 * i, 4.99);
  for (int i = 16; i >= 0; --i) stroke.emplace_back(10.0 + 0.5 * i, 5.01);
  for (int i = 11; i <= 19; ++i) stroke.emplace_back(10.0, 0.5 * i);
  for (int i = 20; i >= 0; --i) stroke.emplace_back(0.5 * i, 10.0);
  for (int i = 19; i >= 1; --i) stroke.emplace_back(0.0, 0.5 * i);
  CHECK_THROWS_WITH_AS(create(stroke, 0.5), doctest::Contains("draw it wider"), InputError);
}

TEST_CASE("create on a circle fits the silhouette within 1% of its size") {
  const Polyline2 c = test::circle(10.0, 120, {3.0, -2.0});
  const Outcome o = create(c);
  CHECK(o.report.converged);
  CHECK(o.report.error_mean < 0.01 * 20.0);
  check_pattern_invariants(o.model);
  // The default resolution gives about 1,500 vertices.
  CHECK(o.model.mesh.num_vertices() > 1100);
  CHECK(o.model.mesh.num_vertices() < 1900);
  // The pattern grew: an inflated pillow is narrower than its flat pattern.
  const auto& front = o.model.pattern.patch(0);
  CHECK(front.area() > 1.15 * signed_area(c));
  // Thicker than flat: about 1.2 x the inflated radius for a Mylar-like pillow, allow a wide band.
  float zmin = 1e9f, zmax = -1e9f;
  for (float z : o.model.mesh.z) {
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
  }
  CHECK(zmax - zmin > 8.0f);
  CHECK(zmax - zmin < 16.0f);
}

TEST_CASE("create at 20k vertices converges on a disc: the seam stays round, no fins" *
          PLUSHIE_SKIP_UNLESS(!kSanitized, "20k vertices through a whole fit take minutes instrumented")) {
  // Without the seams' bending stiffness the balloon-film rim scallops at this resolution, the fit chases
  // the lobes and fins 1.2 cm long grow on the seam (measured: 7 fit iterations, stopped, max gap 1.21 cm).
  const Outcome o = create(test::circle(10.0, 400), 0.28);
  CHECK(o.model.mesh.num_vertices() > 18000);
  CHECK(o.report.converged);
  CHECK(o.report.iterations <= 6);
  CHECK(o.report.error_max < 0.1);
  check_pattern_invariants(o.model);
}

TEST_CASE("create's fit steps scale the whole patch by their uniform part: a disc cut as drawn fits in three steps") {
  // A pillow's silhouette is about 0.76 x its pattern: moving the outline by the gap alone closes about
  // three quarters of it per step (4 steps to converge); the second step asks for the growth the first one
  // showed missing, and the third finds the disc within tolerance.
  CreateParams as_drawn;
  as_drawn.inflated_size = 1.0;
  const Outcome o = create(test::circle(10.0, 400), 0.7, {}, as_drawn);
  CHECK(o.report.converged);
  CHECK(o.report.iterations <= 3);
  CHECK(o.report.error_mean < 0.003 * 28.3);
  check_pattern_invariants(o.model);
}

TEST_CASE("create cuts the pattern larger by a pillow's shrink: fewer fit steps than cut as drawn") {
  CreateParams as_drawn;
  as_drawn.inflated_size = 1.0;
  // A disc inflates to 0.763 of its cut radius whatever its size: cut larger by that, it fits at once.
  const Outcome disc = create(test::circle(10.0, 400), 0.7);
  CHECK(disc.report.converged);
  CHECK(disc.report.iterations == 1);
  // Other outlines shrink by other amounts, and the fit takes the rest in no more steps.
  Polyline2 ellipse;
  for (int i = 0; i < 200; ++i) {
    const double a = 2.0 * M_PI * i / 200;
    ellipse.emplace_back(12.0 * std::cos(a), 6.0 * std::sin(a));
  }
  const Outcome larger = create(ellipse, 0.5), drawn = create(ellipse, 0.5, {}, as_drawn);
  MESSAGE("ellipse: " << larger.report.iterations << " fit steps, " << larger.report.cycles << " iterations cut larger; " << drawn.report.iterations << ", " << drawn.report.cycles << " as drawn; gaps " << larger.report.error_mean << " / " << drawn.report.error_mean);
  CHECK(larger.report.converged);
  CHECK(drawn.report.converged);
  CHECK(larger.report.iterations <= drawn.report.iterations);  // measured 3 and 3 (172 and 148 solver iterations)
  check_pattern_invariants(larger.model);
}

TEST_CASE("create honours the view it was drawn in") {
  const Polyline2 c = test::circle(4.0, 60, {2.0, 1.0});
  View side{90.0, 0.0};
  const Outcome o = create(c, 0.5, side);
  CHECK(o.report.converged);
  // Seen from the side (camera looking along -x), the model's depth axis is world x: the pillow is thin
  // in x and spans the stroke in world z and y.
  double xmin = 1e9, xmax = -1e9, zmin = 1e9, zmax = -1e9;
  for (int v = 0; v < o.model.mesh.num_vertices(); ++v) {
    const Eigen::Vector3d w = o.model.world(v);
    xmin = std::min(xmin, w.x());
    xmax = std::max(xmax, w.x());
    zmin = std::min(zmin, w.z());
    zmax = std::max(zmax, w.z());
  }
  CHECK(zmax - zmin == doctest::Approx(8.0).epsilon(0.05));
  CHECK(xmax - xmin < 0.8 * (zmax - zmin));
  // The view's x axis (stroke x = 2) is world -z for yaw 90: the centre lies at z = -2.
  CHECK(0.5 * (zmin + zmax) == doctest::Approx(-2.0).epsilon(0.05));
}

TEST_CASE("an explicit edge length sets the resolution") {
  const Outcome coarse = create(test::circle(5.0, 80), 0.8);
  const Outcome fine = create(test::circle(5.0, 80), 0.4);
  CHECK(fine.model.mesh.num_vertices() > 3 * coarse.model.mesh.num_vertices());
  CHECK(coarse.model.edge_length == doctest::Approx(0.8));
  check_pattern_invariants(coarse.model);
  check_pattern_invariants(fine.model);
}

TEST_CASE("each shipped example converges and satisfies the pattern invariants") {
  const auto registry = ops::default_registry();
  // Each with a bound on its fit steps a little above what it takes (bear 4, fish 11, star 3; the paper
  // reports about 20): a fit that slows down fails here.
  for (const auto& example : {std::pair{"examples/bear.json", 6}, {"examples/fish.json", 14}, {"examples/star.json", 5}}) {
    const char* name = example.first;  // not a structured binding: clang 14 cannot capture one
    const int steps = example.second;
    CAPTURE(name);
    const Replay r = replay_design(load_design_file(test::source_path(name)), registry, {});
    REQUIRE(r.reports.size() == 1);
    const auto& rep = r.reports[0];
    CHECK(rep.converged);
    CHECK(rep.iterations <= steps);
    // Where the shape is realizable the rim lies on the stroke: the mean gap is well under 1% of the size.
    const Polyline2 stroke = prepare_silhouette(params::read_stroke(
        load_design_file(test::source_path(name)).ops[0], "stroke", "$"));
    CHECK(rep.error_mean < 0.01 * bounding_box(stroke).diagonal().norm());
    CHECK(rep.error_max < 0.03 * bounding_box(stroke).diagonal().norm());
    check_pattern_invariants(r.model);
  }
}

TEST_CASE("a hand-drawn body with six limbs, one 1 cm wide: the fit reaches every limb's tip") {
  // A rim point's gap to the nearest stroke misses the short end of a narrow limb (the limb's sides are
  // half its width away, its tip centimetres): the fit grows the rim towards stroke points it has not
  // reached. Without that this stroke stopped 3.5 cm short of a limb's tip (11% of its size).
  const auto registry = ops::default_registry();
  const std::string path = test::source_path("tests/ops/data/six-limbs.json");
  const Replay r = replay_design(load_design_file(path), registry, {});
  REQUIRE(r.reports.size() == 1);
  const auto& rep = r.reports[0];
  CAPTURE(rep.note);
  CHECK(rep.converged);
  const Polyline2 stroke = prepare_silhouette(params::read_stroke(load_design_file(path).ops[0], "stroke", "$"));
  const double size = bounding_box(stroke).diagonal().norm();
  CHECK(rep.error_mean < 0.01 * size);
  CHECK(rep.error_max < 0.03 * size);
  check_pattern_invariants(r.model);
}

TEST_CASE("a tail about one edge wide is reported with its width and a finer edge length, not as a sharp tip") {
  // A body of radius 8 cm with a tail 1 cm wide and 10 cm long, at the default resolution (edges of
  // about 0.86 cm): the tube has too few triangles around to inflate. The tail's rounded end is as blunt
  // as a 1 cm tail can be, so "draw it blunter" would be wrong advice.
  const auto registry = ops::default_registry();
  const Replay r = replay_design(load_design_file(test::source_path("tests/ops/data/narrow-tail.json")), registry, {});
  REQUIRE(r.reports.size() == 1);
  const auto& rep = r.reports[0];
  CAPTURE(rep.note);
  CHECK_FALSE(rep.converged);
  CHECK(rep.note.find("blunter") == std::string::npos);
  const auto at = rep.note.find("the part there is only about ");
  REQUIRE(at != std::string::npos);
  const double width = std::stod(rep.note.substr(at + std::string("the part there is only about ").size()));
  CHECK(width == doctest::Approx(1.0).epsilon(0.15));
  const auto edge = rep.note.find("set edge_length to about ");
  REQUIRE(edge != std::string::npos);
  const double suggested = std::stod(rep.note.substr(edge + std::string("set edge_length to about ").size()));
  CHECK(suggested < r.model.edge_length / 4);
  check_pattern_invariants(r.model);
}

TEST_CASE("create at 20k vertices converges on the bear, fitted at 20k or first on a coarse mesh" *
          PLUSHIE_SKIP_UNLESS(!kSanitized, "20k vertices through a whole fit take minutes instrumented")) {
  // At 20k vertices the fit's steps at the ears fold the old triangles: those steps remesh the patch, and
  // where the rim swings across the stroke (cloth folding over) the moves are damped. Before both, and
  // with the gaps smoothed over a count of points rather than a length, it took 9 to 16 steps or stalled.
  Design d = load_design_file(test::source_path("examples/bear.json"));
  const Polyline2 stroke = params::read_stroke(d.ops[0], "stroke", "$");
  const double size = bounding_box(stroke).diagonal().norm();
  CreateParams params;
  int most_steps = 0;
  SUBCASE("at the design's edge length from the start") {
    params.coarse_vertices = 0;
    most_steps = 6;  // measured 4
  }
  SUBCASE("first on a coarse mesh, then refined") { most_steps = 9; }  // measured 5 + 2
  CAPTURE(params.coarse_vertices);
  Model m;
  m.edge_length = 0.27;
  CreateOperation op(stroke, View{}, params);
  const OpReport rep = run_operation(m, op, {});
  CHECK(m.mesh.num_vertices() > 15000);
  CHECK(rep.converged);
  CHECK(rep.iterations <= most_steps);
  CHECK(rep.error_mean < 0.003 * size);
  CHECK(op.remeshes() >= 1);
  check_pattern_invariants(m);
}

TEST_CASE("a fine design fits first on a coarse mesh and ends at its own edge length") {
  CreateParams params;
  params.coarse_vertices = 300;  // the default (3000) in miniature: a 2,000-vertex design fits at about 700 first
  CreateOperation op(test::circle(10.0, 200), View{}, params);
  Model m;
  m.edge_length = 0.6;
  const OpReport rep = run_operation(m, op, {});
  CHECK(rep.converged);
  CHECK(rep.iterations >= 2);    // at least one coarse step and one at the design's resolution
  CHECK(op.remeshes() == 1);     // the refinement
  CHECK(m.edge_length == 0.6);
  CHECK(m.mesh.num_vertices() > 1500);
  // The pattern's edges are the design's, scaled by the cut-larger factor (1 / 0.763), not the coarse ones.
  const Patch& front = m.pattern.patches[0];
  double sum = 0;
  int count = 0;
  for (const auto& t : front.triangles())
    for (int k = 0; k < 3; ++k, ++count) sum += (front.uv(t[k]) - front.uv(t[(k + 1) % 3])).norm();
  CHECK(sum / count < 0.6 / 0.763);
  CHECK(sum / count > 0.4 / 0.763);
  check_pattern_invariants(m);
}

namespace {
// Create with its fit steps passed on but not its work while settling: refine() then meshes the fine
// level itself, as it does under a runner that does not settle.
class WithoutSettlingWork final : public Operation {
 public:
  explicit WithoutSettlingWork(CreateOperation& inner) : inner_(inner) {}
  std::string_view name() const override { return inner_.name(); }
  void construct(Model& m) override { inner_.construct(m); }
  FitStatus fit(Model& m) override {
    const FitStatus st = inner_.fit(m);
    settles += st.settle;
    return st;
  }
  int settles = 0;

 private:
  CreateOperation& inner_;
};
}  // namespace

TEST_CASE("the fine level meshed while the coarse shape settles is the one refine() makes itself" * doctest::test_suite("concurrent")) {
  CreateParams params;
  params.coarse_vertices = 300;
  CreateOperation beside(test::circle(10.0, 200), View{}, params);
  Model a;
  a.edge_length = 0.6;
  const OpReport with = run_operation(a, beside, {});
  CreateOperation alone(test::circle(10.0, 200), View{}, params);
  WithoutSettlingWork plain(alone);
  Model b;
  b.edge_length = 0.6;
  const OpReport without = run_operation(b, plain, {});
  CHECK(plain.settles == 1);  // the coarse level's end, once
  CHECK(with.converged);
  CHECK(without.converged);
  CHECK(with.cycles == without.cycles);
  REQUIRE(a.mesh.num_vertices() == b.mesh.num_vertices());
  CHECK(a.mesh.num_vertices() > 1500);
  CHECK(a.mesh.x == b.mesh.x);
  CHECK(a.mesh.z == b.mesh.z);
  CHECK(a.pattern.patches[0].all_uv() == b.pattern.patches[0].all_uv());
  // On one thread the fine level is meshed after the settling instead of beside it: the same bits.
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  CreateOperation serial(test::circle(10.0, 200), View{}, params);
  Model c;
  c.edge_length = 0.6;
  CHECK(run_operation(c, serial, {}).cycles == with.cycles);
  CHECK(c.mesh.x == a.mesh.x);
  CHECK(c.mesh.y == a.mesh.y);
}

TEST_CASE("a fit step the old triangles cannot follow meshes the patch afresh and keeps the pattern sound") {
  // remesh_below > 1: every step remeshes, the path fine meshes take (the 200k bear's first steps could
  // apply 1% to 22% of their move on the old triangles).
  const Design d = load_design_file(test::source_path("examples/bear.json"));
  const Polyline2 stroke = params::read_stroke(d.ops[0], "stroke", "$");
  CreateParams params;
  params.fit.remesh_below = 1.01;
  RunOptions options;
  SUBCASE("ADMM") {}
  SUBCASE("the paper's cycle") { options.solver = SolverKind::PaperCycle; }
  CAPTURE(static_cast<int>(options.solver));
  Model m;
  CreateOperation op(stroke, View{}, params);
  const OpReport rep = run_operation(m, op, options);
  CHECK(op.remeshes() >= 2);
  CHECK(rep.converged);
  CHECK(rep.error_mean < 0.01 * bounding_box(op.silhouette()).diagonal().norm());
  check_pattern_invariants(m);
  // The same two patches and seams, under the same ids; each seam's sides sew the same rim vertices.
  REQUIRE(m.pattern.patches.size() == 2);
  REQUIRE(m.pattern.seams.size() == 2);
  CHECK(m.pattern.patches[0].id + m.pattern.patches[1].id == 1);
  size_t rim = 0;
  for (const Seam& s : m.pattern.seams) {
    CHECK(s.sides[0].vertices.size() == s.sides[1].vertices.size());
    rim += s.sides[0].vertices.size() - 1;
  }
  CHECK(rim == m.pattern.patches[0].boundary_loops()[0].size());
  CHECK(m.mesh.num_vertices() == m.pattern.num_vertices3d());
  CHECK(m.mesh.num_vertices() > 1000);
}

TEST_CASE("a sharp concavity is reported, not looped on") {
  // A crescent-like notch far deeper than a stuffed pillow can follow.
  Polyline2 s;
  for (int i = 0; i < 120; ++i) {
    const double a = 2 * M_PI * i / 120;
    const double r = 8.0 - 6.5 * std::exp(-std::pow((a - M_PI) / 0.12, 2));
    s.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  const Outcome o = create(s, 0.9);
  // It stops on its own rule (the gap stopped closing), not on the fit's cap on steps (measured: 19 of 20).
  CHECK(o.report.iterations < CreateParams{}.fit.max_iterations);
  check_pattern_invariants(o.model);
  REQUIRE_FALSE(o.report.converged);
  CHECK(o.report.note.find("not realizable") != std::string::npos);
  CAPTURE(o.report.note);
  CHECK(o.report.note.find("concavities need more seams") != std::string::npos);  // a notch, not a tip
  CHECK(o.report.error_max > 0.5);  // the notch is not reached
}

TEST_CASE("create needs an empty canvas and leaves a failed document untouched") {
  Outcome o = create(test::circle(3.0, 40), 0.6);
  const Model before = o.model;
  CreateOperation again(test::circle(2.0, 40), View{});
  CHECK_THROWS_WITH_AS(run_operation(o.model, again, {}), doctest::Contains("empty canvas"), InputError);
  CHECK(o.model.mesh.x == before.mesh.x);
  CHECK(o.model.pattern.patches.size() == before.pattern.patches.size());
}

TEST_CASE("the runner reports intermediate shapes and can be cancelled" * doctest::test_suite("concurrent")) {
  Model m;
  m.edge_length = 0.5;
  CreateOperation op(test::circle(3.0, 40), View{});
  std::atomic<bool> cancel{false};
  int shapes = 0;
  RunOptions opt;
  opt.cancel = &cancel;
  opt.on_shape = [&](const Model& w, const RunProgress& p) {
    ++shapes;
    if (p.cycles > 30) cancel = true;  // the ADMM runner reports every 10 steps
  };
  CHECK_THROWS_AS(run_operation(m, op, opt), Cancelled);
  CHECK(shapes >= 3);
  CHECK(m.pattern.patches.empty());  // nothing committed
}
