// The cut operation on hand-drawn strokes: a flat bottom (through the rim seam), a lobe taken off, a cut
// in a side view through one patch only, each fitted so that its stuffed rim lies on the swept stroke;
// and what it refuses.
#include "ops/cut/cut.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <set>

#include "engine/core/error.hpp"
#include "engine/io/design.hpp"
#include "engine/op/runner.hpp"
#include "engine/surgery/two_sided.hpp"
#include "ops/registry.hpp"
#include "ops/create/create.hpp"
#include "support/fixtures.hpp"
#include "support/created.hpp"
#include "support/hand_drawn.hpp"

using namespace plushie;

namespace {

using test::check_outputs;
using test::created;

// A straight stroke from a to b as a hand draws it: uneven spacing, a wandering hand (0.3% of its
// length), ends running past a and b.
Polyline2 hand_line(Eigen::Vector2d a, Eigen::Vector2d b, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.3, 1.7);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector2d d = b - a;
  const Eigen::Vector2d across(-d.y() / d.norm(), d.x() / d.norm());
  const double wander = 0.003 * d.norm();
  const double phase = 6.28 * uni(rng);
  Polyline2 pts;
  for (double t = -0.04; t <= 1.04; t += 0.012 * uni(rng))
    pts.push_back(a + t * d + (wander * std::sin(3.0 * t + phase) + 0.3 * wander * normal(rng)) * across);
  return pts;
}




}  // namespace

TEST_CASE("a cut across a hand-drawn body makes a flat bottom sewn to both sides, at two resolutions") {
  for (double vertices : {0.0, 8000.0}) {
    CAPTURE(vertices);
    Model m = created("circle", vertices);
    const double size = m.size();
    const int32_t patches = static_cast<int32_t>(m.pattern.patches.size());
    double ymin_before = INFINITY;
    for (int32_t v = 0; v < m.mesh.num_vertices(); ++v) ymin_before = std::min(ymin_before, m.world(v).y());
    ops::CutOperation cut(hand_line({-12, -3.5}, {12, -3.0}, 7), View{});
    const OpReport report = run_operation(m, cut, {});
    CAPTURE(report.note);
    check_outputs(m);
    REQUIRE(m.pattern.patches.size() == static_cast<size_t>(patches) + 1);
    // The front and back keep their ids; the cap takes the next one and is sewn to both.
    CHECK(m.pattern.patches[0].id == 0);
    CHECK(m.pattern.patches[1].id == 1);
    const int32_t cap = m.pattern.patches.back().id;
    CHECK(cap == 2);
    int cap_seams = 0;
    std::set<int32_t> partners;
    for (const Seam& s : m.pattern.seams)
      if (s.sides[0].patch == cap) {
        ++cap_seams;
        partners.insert(s.sides[1].patch);
      }
    CHECK(cap_seams >= 2);
    CHECK(partners == std::set<int32_t>{0, 1});
    // The bottom is gone (the stuffed cap bulges below the stroke, as a flat patch sewn in does), and the
    // fitted cut's stuffed rim lies on the swept stroke: within 2% of the size on average, 5% everywhere
    // (unfitted it drew back by 1.5% and 2.4% on average at the two resolutions).
    double ymin = INFINITY;
    for (int32_t v = 0; v < m.mesh.num_vertices(); ++v) ymin = std::min(ymin, m.world(v).y());
    CHECK(ymin > ymin_before + 2.0);
    CHECK(report.converged);
    CHECK(report.iterations >= 2);
    CHECK(report.error_mean > 0.0);
    CHECK(report.error_mean < 0.02 * size);
    CHECK(report.error_max < 0.05 * size);
  }
}

TEST_CASE("a cut across a peanut's neck takes a lobe off, a cut in a side view goes through one patch") {
  {
    Model m = created("peanut");
    auto xmax = [](const Model& model) {
      double x = -INFINITY;
      for (int32_t v = 0; v < model.mesh.num_vertices(); ++v) x = std::max(x, model.world(v).x());
      return x;
    };
    const double before = xmax(m);
    ops::CutOperation cut(hand_line({1.5, -10}, {1.5, 10}, 3), View{});  // upwards: x > 1.5 is removed
    const OpReport report = run_operation(m, cut, {});
    check_outputs(m);
    CHECK(report.converged);
    CHECK(report.error_mean < 0.02 * m.size());
    CHECK(report.error_max < 0.05 * m.size());
    CHECK(xmax(m) < before - 4.0);  // the right lobe is gone (its cap bulges out a little past x = 1.5)
    CHECK(m.pattern.patches.size() == 3);
  }
  {
    Model m = created("circle");
    View side;
    side.yaw_deg = 90.0;
    // In the side view (yaw 90) the view's x is the world's -z... drawn upwards at view x = 2, the cut
    // removes what lies right of it: one side's bulge, through that patch only.
    ops::CutOperation cut(hand_line({2.0, -12}, {2.0, 12}, 5), side);
    const OpReport report = run_operation(m, cut, {});
    CAPTURE(report.note);
    check_outputs(m);
    CHECK(report.converged);
    CHECK(report.error_mean < 0.02 * m.size());
    CHECK(report.error_max < 0.05 * m.size());
    REQUIRE(m.pattern.patches.size() == 3);
    // The loop lies on one patch: it is now a patch with a hole, the cap sewn into it by two seams.
    int holes = 0;
    for (const Patch& p : m.pattern.patches) holes += static_cast<int>(p.boundary_loops().size()) - 1;
    CHECK(holes == 1);
  }
}

TEST_CASE("cut refuses strokes that would leave the model in pieces, and leaves it as it was") {
  Model m = created("circle");
  const std::string before = std::to_string(m.mesh.num_vertices()) + "/" + std::to_string(m.pattern.patches.size());
  // Dipping into the top twice: what stays above the stroke is two separate caps of the body.
  ops::CutOperation w({{-12.0, 9.0}, {-3.0, 4.0}, {0.0, 12.0}, {3.0, 4.0}, {12.0, 9.0}}, View{});
  CHECK_THROWS_WITH_AS(run_operation(m, w, {}), doctest::Contains("separate pieces"), InputError);
  CHECK(std::to_string(m.mesh.num_vertices()) + "/" + std::to_string(m.pattern.patches.size()) == before);
  CHECK_THROWS_WITH_AS(ops::CutOperation({{0, 0}, {NAN, 1}}, View{}), doctest::Contains("not a finite number"), InputError);
  CHECK_THROWS_WITH_AS(ops::CutOperation({{1, 1}, {1, 1}}, View{}), doctest::Contains("fewer than two"), InputError);
}

TEST_CASE("the shipped cut examples replay into models that keep every output rule") {
  const OperationRegistry reg = ops::default_registry();
  for (const char* name : {"bear-sits", "fish-flat-belly"}) {
    CAPTURE(name);
    const Design d = load_design_file(test::source_path(std::string("examples/") + name + ".json"));
    const Replay r = replay_design(d, reg, {});
    check_outputs(r.model);
    REQUIRE(r.reports.size() == 2);
    CHECK(r.reports[1].name == "cut");
    CHECK(r.reports[1].converged);
    CHECK(r.reports[1].error_mean < 0.02 * r.model.size());
    CHECK(r.reports[1].error_max < 0.05 * r.model.size());
    CHECK(r.model.pattern.patches.size() >= 3);
    int caps = 0;
    for (const Patch& p : r.model.pattern.patches) caps += p.name.rfind("cut-", 0) == 0;
    CHECK(caps >= 1);
  }
}

TEST_CASE("a cut across a flat, unstuffed pillow is refused: its cross-section has no depth (a fuzz finding)") {
  Model m = flat_pillow(test::circle(5.0, 60), 0.8);
  const auto before = m.mesh.x;
  ops::CutOperation cut({{-8.0, -1.0}, {8.0, -1.5}}, View{});
  CHECK_THROWS_WITH_AS(cut.construct(m), doctest::Contains("has no depth to close"), InputError);
  CHECK(m.mesh.x == before);
}
