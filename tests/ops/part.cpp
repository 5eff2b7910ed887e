// The part operation on hand-drawn strokes: thin parts on the front and on the top of a body, their base
// held on the body's surface through a later cut, their silhouette on the stroke; the cut's rules for
// thin parts; what it refuses.
#include "ops/part/part.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/core/cholmod_threads.hpp"
#include "engine/core/error.hpp"
#include "engine/core/marks.hpp"
#include "engine/io/design.hpp"
#include "engine/io/export.hpp"
#include "engine/print/print.hpp"
#include "engine/op/runner.hpp"
#include "ops/create/create.hpp"
#include "ops/registry.hpp"
#include "ops/cut/cut.hpp"
#include "support/fixtures.hpp"
#include "support/created.hpp"
#include "support/hand_drawn.hpp"

using namespace plushie;

namespace {

using test::check_outputs;
using test::created;
using test::hand_arch;




// Every attached vertex sits on its body triangle, which is a triangle of the body's patches.
void check_attached(const Model& m, const std::string& part) {
  std::set<std::array<int32_t, 3>> body_faces;
  for (const Patch& p : m.pattern.patches)
    if (p.part != part)
      for (const auto& t : p.triangles()) {
        std::array<int32_t, 3> f{p.vertex3d(t[0]), p.vertex3d(t[1]), p.vertex3d(t[2])};
        std::sort(f.begin(), f.end());
        body_faces.insert(f);
      }
  int held = 0;
  for (const Attachment& a : m.attachments) {
    if (a.part != part) continue;
    ++held;
    std::array<int32_t, 3> f = a.on;
    std::sort(f.begin(), f.end());
    CHECK(body_faces.count(f) == 1);
    Eigen::Vector3d on = Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c) on += a.weights[c] * m.world(a.on[c]);
    CHECK((on - m.world(a.vertex)).norm() < 1e-4);
    CHECK(m.mesh.pinned[a.vertex] == 1);
  }
  CHECK(held >= 3);
}

// The part's silhouette in the view: its front patch's outline without the base, against the stroke.
std::pair<double, double> silhouette_gap(const Model& m, const std::string& part, const Polyline2& stroke, const View& view) {
  std::set<int32_t> base;  // a thin part's held vertices, a fat part's sewn to the body
  for (const Attachment& a : m.attachments)
    if (a.part == part) base.insert(a.vertex);
  for (const Patch& p : m.pattern.patches)
    if (p.part != part)
      for (int32_t i = 0; i < p.num_vertices(); ++i) base.insert(p.vertex3d(i));
  const PolygonDistance curve(stroke, false);
  double sum = 0.0, largest = 0.0;
  int n = 0;
  for (const Patch& p : m.pattern.patches) {
    if (p.part != part || p.name != part + "-front") continue;
    const auto loops = p.boundary_loops();
    for (int32_t v : loops.front()) {
      if (base.count(p.vertex3d(v))) continue;
      const double d = curve.distance(view.to_view(m.world(p.vertex3d(v))).head<2>());
      sum += d;
      largest = std::max(largest, d);
      ++n;
    }
  }
  REQUIRE(n > 0);
  return {sum / n, largest};
}

}  // namespace

TEST_CASE("a thin part on the front of a hand-drawn body: a pocket held on the body, its silhouette on the stroke") {
  for (double vertices : {0.0, 8000.0}) {
    CAPTURE(vertices);
    Model m = created("circle", vertices);
    const size_t body_patches = m.pattern.patches.size();
    const int32_t body_vertices = m.mesh.num_vertices();
    const Polyline2 stroke = hand_arch({-2.2, 3.6}, {2.2, 3.8}, 5.5, 11);
    const double size = bounding_box(stroke).diagonal().norm();
    ops::PartOperation part(stroke, View{}, ops::PartKind::Thin, "ear");
    const OpReport report = run_operation(m, part, {});
    CAPTURE(report.note);
    check_outputs(m);
    CHECK(report.converged);
    REQUIRE(m.pattern.patches.size() == body_patches + 2);
    const Patch& front = m.pattern.patches[body_patches];
    CHECK(front.part == "ear");
    CHECK(front.name == "ear-front");
    CHECK(m.pattern.patches.back().name == "ear-back");
    check_attached(m, "ear");
    // The body is as it was: its vertices only, not held, the part's after them.
    for (const Attachment& a : m.attachments) CHECK(a.vertex >= body_vertices);
    // The silhouette lies on the stroke: within 2% of the stroke's size on average.
    const auto [mean, largest] = silhouette_gap(m, "ear", stroke, View{});
    MESSAGE("ear silhouette to stroke: mean " << mean << " cm, max " << largest << " cm, size " << size);
    CHECK(mean < 0.02 * size);
    CHECK(largest < 0.06 * size);
    // The base's pattern length is the body line's: the pins do not stretch it.
    double pattern_base = 0.0, body_base = 0.0;
    std::vector<int32_t> base;
    const auto loops = front.boundary_loops();
    std::set<int32_t> held;
    for (const Attachment& a : m.attachments) held.insert(a.vertex);
    const auto& loop = loops.front();
    for (size_t k = 0; k < loop.size(); ++k) {
      const int32_t a = loop[k], b = loop[(k + 1) % loop.size()];
      if (held.count(front.vertex3d(a)) && held.count(front.vertex3d(b))) {
        pattern_base += (front.uv(b) - front.uv(a)).norm();
        body_base += (m.world(front.vertex3d(b)) - m.world(front.vertex3d(a))).norm();
      }
    }
    CHECK(body_base <= pattern_base * 1.03);
    CHECK(body_base > 0.9 * pattern_base);
  }
}

TEST_CASE("a thin part drawn from above on the top of a body sticks out where the stroke says") {
  Model m = created("ellipse");
  View top;
  top.pitch_deg = -90.0;  // looking down: view x is world x, view y is world -z
  // The top seen from above is a narrow band; a tail from the middle of it out to the back (view +y).
  const Polyline2 stroke = hand_arch({-1.0, -0.4}, {1.0, -0.4}, 6.0, 5);
  ops::PartOperation part(stroke, top, ops::PartKind::Thin, "tail");
  const OpReport report = run_operation(m, part, {});
  CAPTURE(report.note);
  check_outputs(m);
  CHECK(report.converged);
  check_attached(m, "tail");
  const double size = bounding_box(stroke).diagonal().norm();
  const auto [mean, largest] = silhouette_gap(m, "tail", stroke, top);
  MESSAGE("tail silhouette to stroke: mean " << mean << " cm, max " << largest << " cm");
  CHECK(mean < 0.02 * size);
  // It points to the back: its far end is well behind the body.
  double zmin = INFINITY;
  for (const Patch& p : m.pattern.patches)
    if (p.part == "tail")
      for (int32_t i = 0; i < p.num_vertices(); ++i) zmin = std::min(zmin, m.world(p.vertex3d(i)).z());
  CHECK(zmin < -4.0);
}

TEST_CASE("a thin part follows the body through a later cut, a cut takes it with its whole base or refuses its base") {
  Model m = created("circle");
  const Polyline2 stroke = hand_arch({-2.0, 3.8}, {2.0, 3.8}, 5.0, 3);
  ops::PartOperation part(stroke, View{}, ops::PartKind::Thin, "ear");
  REQUIRE(run_operation(m, part, {}).converged);
  const Model with_ear = m;
  {
    // A flat bottom: the body changes shape, the ear's base is re-read on it.
    ops::CutOperation cut({{-12.0, -3.0}, {12.0, -3.5}}, View{});
    const OpReport report = run_operation(m, cut, {});
    check_outputs(m);
    CHECK(report.converged);
    check_attached(m, "ear");
    CHECK(m.attachments.size() == with_ear.attachments.size());
    int ear_patches = 0;
    for (const Patch& p : m.pattern.patches) ear_patches += p.part == "ear";
    CHECK(ear_patches == 2);
  }
  {
    // A cut through the base is refused, the model left as it was.
    Model copy = with_ear;
    ops::CutOperation cut({{0.3, 12.0}, {0.3, -12.0}}, View{});
    CHECK_THROWS_WITH_AS(run_operation(copy, cut, {}), doctest::Contains("crosses the base of the thin part \"ear\""), InputError);
    CHECK(copy.mesh.x == with_ear.mesh.x);
    CHECK(copy.attachments.size() == with_ear.attachments.size());
  }
  {
    // A cut that takes the top of the head, base and all, takes the ear with it.
    Model copy = with_ear;
    ops::CutOperation cut({{12.0, 2.5}, {-12.0, 2.5}}, View{});  // leftwards: what lies above is removed
    const OpReport report = run_operation(copy, cut, {});
    check_outputs(copy);
    CHECK(report.converged);
    CHECK(copy.attachments.empty());
    for (const Patch& p : copy.pattern.patches) CHECK(p.part != "ear");
  }
}

TEST_CASE("part refuses ends off the model, ends too close, a folded stroke, a name in use, and leaves the model as it was") {
  Model m = created("circle");
  const auto before = m.mesh.x;
  auto refuses = [&](Polyline2 stroke, const std::string& name, const char* says) {
    CAPTURE(says);
    ops::PartOperation part(std::move(stroke), View{}, ops::PartKind::Thin, name);
    CHECK_THROWS_WITH_AS(run_operation(m, part, {}), doctest::Contains(says), InputError);
    CHECK(m.mesh.x == before);
  };
  refuses({{-2, 3.6}, {-1, 12}, {1, 12}, {20, 20}}, "", "ends off the model");
  refuses({{-20, 20}, {-1, 12}, {1, 12}, {2, 3.6}}, "", "starts off the model");
  refuses({{0, 3.6}, {0, 12}, {0.05, 3.6}}, "", "too close for a base");
  refuses({{-2, 0}, {-1, 2}, {1, 2}, {2, 0}}, "", "never leaves the model");
  // Out past the base line and back: the outline would cross its own base.
  refuses({{-2, 3.6}, {-1, 12}, {3, 8}, {0, 2}, {2, 3.6}}, "", "folds back over its own base line");
  CHECK_THROWS_WITH_AS(ops::PartOperation({{0, 0}, {1, 2}, {0, 2}, {1, 0}}, View{}, ops::PartKind::Thin),
                       doctest::Contains("crosses itself"), InputError);
  ops::PartOperation first(hand_arch({-2.0, 3.8}, {2.0, 3.8}, 5.5, 1), View{}, ops::PartKind::Thin, "ear");
  REQUIRE(run_operation(m, first, {}).converged);
  const auto with_ear = m.mesh.x;
  ops::PartOperation second(hand_arch({-4.0, 1.0}, {-3.0, 3.0}, 4.0, 2), View{}, ops::PartKind::Thin, "ear");
  CHECK_THROWS_WITH_AS(run_operation(m, second, {}), doctest::Contains("has a part named \"ear\""), InputError);
  CHECK(m.mesh.x == with_ear);
  // Without a name, a part is part-N.
  ops::PartOperation unnamed(hand_arch({-4.6, 1.0}, {-3.4, 3.2}, 4.0, 2), View{}, ops::PartKind::Thin);
  REQUIRE(run_operation(m, unnamed, {}).converged);
  CHECK(unnamed.part_name() == "part-1");
  check_outputs(m);
}

TEST_CASE("a thin part's base is a mark on the body piece it is sewn to, and the sewing plan sews it on by hand last") {
  Model m = created("circle");
  const Polyline2 stroke = hand_arch({-2.0, 3.8}, {2.0, 3.8}, 5.0, 4);
  ops::PartOperation part(stroke, View{}, ops::PartKind::Thin, "ear");
  REQUIRE(run_operation(m, part, {}).converged);
  const std::vector<Mark> marks = attachment_marks(m);
  REQUIRE(marks.size() == 1);
  CHECK(marks[0].kind == "attach");
  CHECK(marks[0].part == "ear");
  const Patch& front = m.pattern.patch(marks[0].patch);
  CHECK(front.part == "body");
  CHECK(marks[0].points.size() == m.attachments.size());
  Polyline2 outline;
  const auto loops = front.boundary_loops();
  for (int32_t v : loops.front()) outline.push_back(front.uv(v));
  for (const auto& q : marks[0].points) CHECK(point_in_polygon(q, outline));
  // The mark runs along the base: as long on the body's pattern as the base is on the ear's (within the
  // cloth's stretch and the body piece's own shrink, 20%).
  const print::SewingPlan plan = print::plan_sewing(m);
  REQUIRE_FALSE(plan.steps.empty());
  const print::SewingStep& last = plan.steps.back();
  CHECK(last.base);
  CHECK(last.part == "ear");
  CHECK(plan.attach_length == doctest::Approx(last.length));
  CHECK(open_length(marks[0].points) == doctest::Approx(last.length).epsilon(0.2));
  int bases = 0;
  for (const auto& st : plan.steps) bases += st.base;
  CHECK(bases == 1);
  CHECK(plan.minutes == doctest::Approx(print::estimate_minutes(plan.pieces, plan.darts, plan.seam_length,
                                                                plan.opening_length, plan.attach_length)));
  bool says = false;
  for (const auto& line : print::sewing_guide_lines(plan, m.pattern, print::Units::Cm))
    says = says || line.find("Sew each thin part on by hand") != std::string::npos;
  CHECK(says);
  const nlohmann::json pattern = nlohmann::json::parse(pattern_json(m));
  REQUIRE(pattern["marks"].size() == 1);
  CHECK(pattern["marks"][0]["part"] == "ear");
  CHECK(pattern["marks"][0]["patch"] == marks[0].patch);
  CHECK(pattern["patches"][static_cast<size_t>(m.pattern.patches.size() - 1)]["part"] == "ear");
}

TEST_CASE("the shipped part examples replay into models that keep every output rule, each part on its stroke") {
  const OperationRegistry reg = ops::default_registry();
  for (const char* name : {"bear-cub", "bunny"}) {
    CAPTURE(name);
    const Design d = load_design_file(test::source_path(std::string("examples/") + name + ".json"));
    const Replay r = replay_design(d, reg, {});
    check_outputs(r.model);
    REQUIRE(r.reports.size() == d.ops.size());
    int parts = 0;
    for (size_t k = 0; k < d.ops.size(); ++k) {
      CAPTURE(k);
      CHECK(r.reports[k].converged);
      if (d.ops[k]["op"] != "part") continue;
      ++parts;
      Polyline2 stroke;
      for (const auto& p : d.ops[k]["stroke"]) stroke.emplace_back(p[0].get<double>(), p[1].get<double>());
      const std::string part = d.ops[k]["name"].get<std::string>();
      if (d.ops[k]["kind"] == "thin") check_attached(r.model, part);
      // Each part's silhouette on its stroke when it was made (later ops move the body it hangs on).
      CHECK(r.reports[k].error_mean < 0.02 * bounding_box(stroke).diagonal().norm());
    }
    CHECK(parts >= 2);
    CHECK(attachment_marks(r.model).size() >= 2);
  }
}

TEST_CASE("a fat part at the side of a hand-drawn body is sewn into a hole it opens, its silhouette on the stroke") {
  for (double vertices : {0.0, 8000.0}) {
    CAPTURE(vertices);
    Model m = created("circle", vertices);
    const double volume = m.mesh.volume();
    const size_t body_patches = m.pattern.patches.size();
    // An arm out of the right side of the circle (radius 8 as drawn): its ends on the front, 3 cm apart.
    const Polyline2 stroke = hand_arch({5.6, 1.5}, {5.6, -1.5}, 5.0, 21);
    ops::PartOperation part(stroke, View{}, ops::PartKind::Fat, "arm");
    const OpReport report = run_operation(m, part, {});
    CAPTURE(report.note);
    check_outputs(m);
    CHECK(report.converged);
    REQUIRE(m.pattern.patches.size() == body_patches + 2);
    CHECK(m.attachments.empty());  // sewn in, not held
    // The part's pieces are sewn to the body (its base) and to each other (round the stroke).
    std::set<std::pair<std::string, std::string>> joins;
    for (const Seam& seam : m.pattern.seams)
      joins.insert({m.pattern.patch(seam.sides[0].patch).part, m.pattern.patch(seam.sides[1].patch).part});
    CHECK(joins.count({"arm", "body"}) == 1);
    CHECK(joins.count({"arm", "arm"}) == 1);
    CHECK(m.mesh.volume() > volume);  // one stuffed volume, the arm's added
    const double size = bounding_box(stroke).diagonal().norm();
    const auto [mean, largest] = silhouette_gap(m, "arm", stroke, View{});
    MESSAGE("arm silhouette to stroke: mean " << mean << " cm, max " << largest << " cm, size " << size);
    CHECK(mean < 0.02 * size);
    // It reaches out where the stroke does.
    double xmax = -INFINITY;
    for (int32_t v = 0; v < m.mesh.num_vertices(); ++v) xmax = std::max(xmax, m.world(v).x());
    CHECK(xmax > 9.5);
  }
}

TEST_CASE("a fat part whose base crosses the rim seam opens both pieces and is sewn to each") {
  Model m = created("circle");
  // Ends right at the silhouette: the elliptic base wraps round the side, over the rim seam.
  const Polyline2 stroke = hand_arch({7.5, 1.6}, {7.5, -1.6}, 4.5, 23);
  ops::PartOperation part(stroke, View{}, ops::PartKind::Fat, "arm");
  const OpReport report = run_operation(m, part, {});
  CAPTURE(report.note);
  check_outputs(m);
  std::set<int32_t> body_partners;
  for (const Seam& seam : m.pattern.seams)
    if (m.pattern.patch(seam.sides[0].patch).part == "arm" && m.pattern.patch(seam.sides[1].patch).part == "body")
      body_partners.insert(seam.sides[1].patch);
  CHECK(body_partners.size() == 2);  // the front and the back
  const auto [mean, largest] = silhouette_gap(m, "arm", stroke, View{});
  MESSAGE("across the seam: mean " << mean << " cm, max " << largest << " cm, converged " << report.converged);
  CHECK(mean < 0.05 * bounding_box(stroke).diagonal().norm());
}

TEST_CASE("a fat part refuses a base over a thin part's, and the model stays as it was") {
  Model m = created("circle");
  ops::PartOperation ear(hand_arch({-2.0, 6.4}, {2.0, 6.4}, 4.0, 1), View{}, ops::PartKind::Thin, "ear");
  REQUIRE(run_operation(m, ear, {}).converged);
  const auto before = m.mesh.x;
  ops::PartOperation fat(hand_arch({-2.4, 6.0}, {2.4, 6.0}, 4.0, 2), View{}, ops::PartKind::Fat, "hat");
  CHECK_THROWS_WITH_AS(run_operation(m, fat, {}), doctest::Contains("covers the base of the thin part \"ear\""), InputError);
  CHECK(m.mesh.x == before);
}

TEST_CASE("both candidates of a part stroke computed at once give what each gives alone" * doctest::test_suite("concurrent")) {
  const Model m = created("circle");
  const Polyline2 stroke = hand_arch({5.6, 1.5}, {5.6, -1.5}, 5.0, 21);
  const CholmodWaits before = cholmod_waits();
  const auto both = ops::part_candidates(m, stroke, View{}, "arm");
  const CholmodWaits after = cholmod_waits();
  // At this size every factor is simplicial: CHOLMOD's calls take no lock, so the two never wait.
  CHECK(after.calls > before.calls);
  CHECK(after.locks == before.locks);
  REQUIRE(both[0].kind == ops::PartKind::Fat);
  REQUIRE(both[1].kind == ops::PartKind::Thin);
  for (const auto& c : both) {
    CAPTURE(c.refused);
    REQUIRE(c.model);
    Model alone = m;
    ops::PartOperation op(stroke, View{}, c.kind, "arm");
    const OpReport rep = run_operation(alone, op, {});
    CHECK(rep.converged == c.report.converged);
    CHECK(rep.cycles == c.report.cycles);
    CHECK(alone.mesh.x == c.model->mesh.x);
    CHECK(alone.mesh.z == c.model->mesh.z);
    CHECK(pattern_json(alone) == pattern_json(*c.model));
  }
  CHECK(both[0].model->attachments.empty());
  CHECK_FALSE(both[1].model->attachments.empty());
  // A kind that is refused says why; the other is still offered.
  const Polyline2 inward = hand_arch({5.6, -1.5}, {5.6, 1.5}, 3.0, 4);  // stays over the body
  const auto refused = ops::part_candidates(m, inward, View{}, "arm");
  CHECK(refused[0].refused.find("never leaves the model") != std::string::npos);
  CHECK_FALSE(refused[1].model);
}
