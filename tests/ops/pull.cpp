// The pull operation on hand-drawn bodies at two resolutions: the grabbed seam vertex reaches its target,
// both sides of every seam keep their lengths at every step, a drag of many targets ends where its last
// target alone does, the fall-off grows with the drag; a part's and a cut's seams pulled; what it refuses.
#include "ops/pull/pull.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "engine/core/error.hpp"
#include "engine/op/runner.hpp"
#include "ops/cut/cut.hpp"
#include "ops/part/part.hpp"
#include "ops/pattern_pull/pattern_pull.hpp"
#include "support/created.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

namespace {

using test::check_outputs;
using test::created;


// The seam vertex seen farthest in direction `dir` of the view plane, and where a hand grabs it: a little
// outside the rim, off by up to 0.5% of the size.
Eigen::Vector2d grab_beside(const Model& m, const View& view, Eigen::Vector2d dir, unsigned seed) {
  dir.normalize();
  double best = -1e300;
  Eigen::Vector2d at(0, 0);
  for (const Seam& s : m.pattern.seams) {
    const Patch& p = m.pattern.patch(s.sides[0].patch);
    for (int32_t i : s.sides[0].vertices) {
      const Eigen::Vector2d q = view.to_view(m.world(p.vertex3d(i))).head<2>();
      if (q.dot(dir) > best) best = q.dot(dir), at = q;
    }
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.005, 0.005);
  const double size = m.size();
  return at + 0.005 * size * dir + size * Eigen::Vector2d(jitter(rng), jitter(rng));
}

// A drag as a hand makes it: from the grab to `to`, uneven steps, a wandering hand.
Polyline2 hand_drag(Eigen::Vector2d from, Eigen::Vector2d to, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.3, 1.7), wobble(-1.0, 1.0);
  std::vector<double> t(n);
  double sum = 0;
  for (double& x : t) sum += (x = uni(rng));
  Polyline2 out;
  double acc = 0;
  const Eigen::Vector2d d = to - from, across(-d.y(), d.x());
  for (int k = 0; k < n; ++k) {
    acc += t[k] / sum;
    const double w = k + 1 < n ? 0.02 * wobble(rng) : 0.0;
    out.push_back(from + acc * d + w * across);
  }
  return out;
}

}  // namespace

TEST_CASE("a rim seam pulled out reaches its target on hand-drawn bodies at two resolutions, the seams sewable at every step") {
  for (const char* shape : {"circle", "blob", "bean"})
    for (double vertices : {1500.0, 8000.0}) {
      CAPTURE(shape);
      CAPTURE(vertices);
      const Model start = created(shape, vertices);
      const double size = start.size();
      const View view;
      const Eigen::Vector2d grab = grab_beside(start, view, {1.0, 0.3}, 7);
      const Eigen::Vector2d to = grab + 0.1 * size * Eigen::Vector2d(1.0, 0.3).normalized();
      Model m = start;
      ops::PullOperation op(grab, hand_drag(grab, to, 5, 3), view);
      double worst_mismatch = 0.0;
      RunOptions opt;
      opt.on_shape = [&](const Model& w, const RunProgress&) { worst_mismatch = std::max(worst_mismatch, w.pattern.max_seam_mismatch()); };
      const OpReport rep = run_operation(m, op, opt);
      CAPTURE(rep.note);
      CHECK(rep.converged);
      const Eigen::Vector3d target = ops::pull_target(op.grabbed(), view, to);
      CHECK((m.world(op.grabbed().vertex) - target).norm() <= 0.02 * size);
      CHECK(rep.error_max == doctest::Approx((m.world(op.grabbed().vertex) - target).norm()));
      CHECK(worst_mismatch <= 0.01);
      check_outputs(m);
      // The model grew where it was pulled, not elsewhere: the vertex moved out by about the drag.
      CHECK((op.grabbed().start - target).norm() > 0.08 * size);
    }
}

TEST_CASE("a drag of many targets ends where its last target alone does, and the fall-off grows with the drag") {
  const Model start = created("blob", 3000);
  const double size = start.size();
  const View view;
  const Eigen::Vector2d grab = grab_beside(start, view, {-1.0, 0.2}, 11);
  const Eigen::Vector2d to = grab + 0.09 * size * Eigen::Vector2d(-1.0, 0.2).normalized();
  const Polyline2 drag = hand_drag(grab, to, 7, 5);
  ops::PullDrag session(start, grab, view);
  size_t peeled_before = 0;
  double reach_before = 0.0;
  for (const auto& cursor : drag) {
    const OpReport rep = session.to(cursor);
    CHECK(rep.converged);
    CHECK(session.state().pattern.max_seam_mismatch() <= 0.01);
    // The farther the drag, the longer the stretch of seam that moves.
    ops::PullOperation probe(std::make_shared<ops::PullGrab>(session.grabbed()), std::make_shared<Pattern>(start.pattern), cursor, view);
    Model scratch = start;
    probe.construct(scratch);
    CHECK(probe.edit().reach() >= reach_before);
    CHECK(probe.edit().peeled().size() >= peeled_before);
    reach_before = probe.edit().reach();
    peeled_before = probe.edit().peeled().size();
  }
  CHECK(peeled_before > 10);
  Model direct = start;
  ops::PullOperation last(grab, {drag.back()}, view);
  REQUIRE(run_operation(direct, last, {}).converged);
  const Model& dragged = session.state();
  double pattern_gap = 0.0, shape_gap = 0.0, shape_mean = 0.0;
  for (size_t p = 0; p < start.pattern.patches.size(); ++p)
    for (int32_t i = 0; i < start.pattern.patches[p].num_vertices(); ++i)
      pattern_gap = std::max(pattern_gap, (dragged.pattern.patches[p].uv(i) - direct.pattern.patches[p].uv(i)).norm());
  for (int32_t v = 0; v < start.mesh.num_vertices(); ++v) {
    shape_gap = std::max(shape_gap, (dragged.world(v) - direct.world(v)).norm());
    shape_mean += (dragged.world(v) - direct.world(v)).norm() / start.mesh.num_vertices();
  }
  CAPTURE(shape_mean / size);
  CAPTURE(pattern_gap / size);
  CAPTURE(shape_gap / size);
  // The stuffed cloth crimps along the seams, and a crimp may settle a little otherwise from another
  // warm start; the grabbed vertex sits on such a crimp, so the edit (along the seam the cloth slides a
  // third as much as the edit) differs by about that much: within 0.1% of the size (0.065% here). The
  // shape on average, the crimps' largest gap looser.
  CHECK(pattern_gap <= 0.001 * size);
  CHECK(shape_mean <= 0.002 * size);
  CHECK(shape_gap <= 0.01 * size);
}

TEST_CASE("a cut's seam and a fat part's seam pulled: every piece stays cuttable and sewable, and the report says how far it stayed") {
  Model m = created("circle", 2000);
  // The bottom cut flat: its cap's seam seen edge-on from the front, along the bottom.
  ops::CutOperation cut({{-12.0, -5.0}, {12.0, -5.2}}, View{});
  REQUIRE(run_operation(m, cut, {}).converged);
  const double size = m.size();
  const View view;
  // The edit moves each side outward in its own frame: at a crease between pieces (the cap's seam) the
  // seam moves along the crease's bisector, not across it, so a target straight below is not reached
  // (docs/ops/pull.md); what must hold is what holds for every output, and an honest report.
  auto pulled_ok = [&](const Model& before, const Eigen::Vector2d& grab, const Eigen::Vector2d& to) {
    Model pulled = before;
    ops::PullOperation op(grab, {to}, view);
    const OpReport rep = run_operation(pulled, op, {});
    CAPTURE(rep.note);
    check_outputs(pulled);
    if (!rep.converged) CHECK(rep.note.find("stayed") != std::string::npos);
    else CHECK(rep.error_max <= 0.02 * size);
    return op.edit().peeled();
  };
  const Eigen::Vector2d bottom = grab_beside(m, view, {0.1, -1.0}, 2);
  const auto peeled = pulled_ok(m, bottom, bottom + 0.06 * size * Eigen::Vector2d(0.1, -1.0).normalized());
  bool on_cap = false;
  for (const auto& pv : peeled) on_cap = on_cap || pv.patch == m.pattern.patches.back().id;
  CHECK(on_cap);
  // A fat arm on the side, its tip pulled longer.
  ops::PartOperation arm(test::hand_arch({5.6, 1.5}, {5.6, -1.5}, 5.0, 21), View{}, ops::PartKind::Fat, "arm");
  REQUIRE(run_operation(m, arm, {}).converged);
  const Eigen::Vector2d tip = grab_beside(m, view, {1.0, 0.0}, 4);
  for (const auto& pv : pulled_ok(m, tip, tip + Eigen::Vector2d(0.05 * size, 0.0))) CHECK(m.pattern.patch(pv.patch).part == "arm");
}

TEST_CASE("a target the pattern cannot reach ends as close as it can and says how far it stayed") {
  const Model start = created("circle", 1500);
  const double size = start.size();
  const View view;
  const Eigen::Vector2d grab = grab_beside(start, view, {1.0, 0.0}, 9);
  // Into the body, past its middle: the rim cannot go there without the pieces folding.
  Model m = start;
  ops::PullOperation op(grab, {grab - Eigen::Vector2d(0.55 * size, 0.0)}, view);
  const OpReport rep = run_operation(m, op, {});
  CHECK_FALSE(rep.converged);
  CHECK(rep.note.find("stayed") != std::string::npos);
  CHECK(rep.error_max > 0.05 * size);
  check_outputs(m);
}

TEST_CASE("pull refuses a grab near no seam, a target beyond the model's size and an empty drag, the model unchanged") {
  const Model start = created("circle", 1500);
  const View view;
  Model m = start;
  ops::PullOperation nowhere({0.0, 0.0}, {{1.0, 0.0}}, view);
  CHECK_THROWS_WITH_AS(run_operation(m, nowhere, {}), doctest::Contains("no visible seam"), InputError);
  const Eigen::Vector2d grab = grab_beside(start, view, {1.0, 0.0}, 1);
  ops::PullOperation far(grab, {grab + Eigen::Vector2d(1.0, 0.0), grab + Eigen::Vector2d(200.0, 0.0)}, view);
  CHECK_THROWS_WITH_AS(run_operation(m, far, {}), doctest::Contains("more than the model's size"), InputError);
  ops::PullOperation empty(grab, {}, view);
  CHECK_THROWS_WITH_AS(run_operation(m, empty, {}), doctest::Contains("drag is empty"), InputError);
  CHECK(m.mesh.x == start.mesh.x);
  // Seen from behind, the front's rim is still the rim; a grab in an empty place beside it is not.
  ops::PullOperation beside(grab + Eigen::Vector2d(3.0, 0.0), {grab + Eigen::Vector2d(4.0, 0.0)}, view);
  CHECK_THROWS_AS(run_operation(m, beside, {}), InputError);
}

TEST_CASE("a piece's edge dragged in the pattern lands on the drag's end, its partner follows, the seams stay sewable and the shape follows") {
  for (double vertices : {1500.0, 6000.0}) {
    CAPTURE(vertices);
    const Model start = created("pear", vertices);
    const Patch& front = start.pattern.patches.front();
    // The front piece's rightmost outline vertex, grabbed a little off it; dragged out and up.
    int32_t right = 0;
    for (int32_t i = 0; i < front.num_vertices(); ++i)
      if (front.uv(i).x() > front.uv(right).x()) right = i;
    const Eigen::Vector2d grab = front.uv(right) + Eigen::Vector2d(0.05, -0.03);
    const Eigen::Vector2d to = front.uv(right) + Eigen::Vector2d(1.6, 0.4);
    Model m = start;
    ops::PatternPullOperation op(front.id, grab, {front.uv(right) + Eigen::Vector2d(0.8, 0.1), to});
    const OpReport rep = run_operation(m, op, {});
    CAPTURE(rep.note);
    CHECK(rep.converged);
    CHECK(op.grabbed_vertex() == right);
    CHECK((m.pattern.patches.front().uv(right) - to).norm() < 1e-9);
    CHECK(rep.error_max < 1e-9);
    check_outputs(m);
    // The back piece's copy of the vertex moved too (its partner), and the 3D vertex moved outward.
    const int32_t v3 = front.vertex3d(right);
    bool partner_moved = false;
    for (const auto& pv : op.edit().peeled())
      if (pv.patch != front.id && start.pattern.patch(pv.patch).vertex3d(pv.vertex) == v3)
        partner_moved = (m.pattern.patch(pv.patch).uv(pv.vertex) - start.pattern.patch(pv.patch).uv(pv.vertex)).norm() > 1.0;
    CHECK(partner_moved);
    CHECK(m.world(v3).x() > start.world(v3).x() + 0.8);
    // Only a stretch of the outline moved: the vertices beyond the reach stayed.
    int moved = 0;
    for (int32_t i = 0; i < front.num_vertices(); ++i) moved += (m.pattern.patches.front().uv(i) - front.uv(i)).norm() > 1e-9;
    CHECK(moved > 10);
    CHECK(moved < front.num_vertices());
  }
}
