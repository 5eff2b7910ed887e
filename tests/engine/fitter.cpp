// The engine's outline fitter (engine/fit/) on its own, outside create: an open run of a pillow's rim
// fitted to an open target with the rest of the pattern held, its seam partners following by their
// seams' frames; and open curves' distances.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "engine/fit/outline_fitter.hpp"
#include "engine/op/runner.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

namespace {

// The front patch's outline loop, rotated to start at the vertex nearest to angle -90 degrees.
std::vector<int32_t> front_loop_from_bottom(const Model& m) {
  const Patch& front = m.pattern.patch(0);
  std::vector<int32_t> loop = front.boundary_loops().front();
  size_t bottom = 0;
  for (size_t k = 0; k < loop.size(); ++k)
    if (front.uv(loop[k]).y() < front.uv(loop[bottom]).y()) bottom = k;
  std::rotate(loop.begin(), loop.begin() + static_cast<std::ptrdiff_t>(bottom), loop.end());
  return loop;
}

// Pushes the top of a pillow out: the front rim between lo_deg and hi_deg (about the centre, flat
// pattern) is fitted to the stuffed rim seen there at the first fit, moved out radially by up to `bump`
// cm (a sin^2 bump, zero at the run's ends). Everything else is held: the run's ends, the rest of the
// outline. The back follows by the seams (no mirror).
class BumpOperation final : public Operation {
 public:
  BumpOperation(double lo_deg, double hi_deg, double bump, int32_t mirror_patch = -1, int max_iterations = 20)
      : lo_(lo_deg), hi_(hi_deg), bump_(bump), mirror_(mirror_patch), max_iterations_(max_iterations) {}
  std::string_view name() const override { return "test-bump"; }
  void construct(Model& m) override {
    m = flat_pillow(test::circle(4.0, 120), 0.35);
    const Patch& front = m.pattern.patch(0);
    run_.patch = 0;
    run_.closed = false;
    run_.mirror_patch = mirror_;
    for (int32_t v : front_loop_from_bottom(m)) {
      const double a = std::atan2(front.uv(v).y(), front.uv(v).x()) * 180.0 / std::numbers::pi;
      if (a >= lo_ && a <= hi_) run_.vertices.push_back(v);
    }
    // The run counter-clockwise (inside on its left): from lo_ to hi_.
    if (!run_.vertices.empty() && front.uv(run_.vertices.front()).x() < front.uv(run_.vertices.back()).x())
      std::reverse(run_.vertices.begin(), run_.vertices.end());
  }
  FitStatus fit(Model& m) override {
    if (!fitter_) {
      const Patch& front = m.pattern.patch(0);
      Polyline2 seen;
      for (int32_t v : run_.vertices) seen.push_back(View{}.to_view(m.world(front.vertex3d(v))).head<2>());
      const std::vector<double> along = cumulative_lengths(seen);
      Polyline2 target;
      for (size_t k = 0; k < seen.size(); ++k) {
        const double t = along[k] / along.back();
        const double s = std::sin(std::numbers::pi * t);
        target.push_back(seen[k] + bump_ * s * s * seen[k].normalized());
      }
      fit::FitParams params;
      params.max_iterations = max_iterations_;
      fitter_.emplace(target, false, View{}, params, 8.0);
      fitter_->set_run(m, run_);
      first_uv_ = front.all_uv();
    }
    FitStatus st = fitter_->step(m);
    if (!first_error_) first_error_ = st.error_mean;
    return st;
  }
  const fit::FitRun& run() const { return run_; }
  const std::vector<Eigen::Vector2d>& first_uv() const { return first_uv_; }
  double first_error() const { return first_error_.value_or(-1.0); }

 private:
  double lo_, hi_, bump_;
  int32_t mirror_;
  int max_iterations_;
  fit::FitRun run_;
  std::optional<fit::OutlineFitter> fitter_;
  std::vector<Eigen::Vector2d> first_uv_;
  std::optional<double> first_error_;
};

}  // namespace

TEST_CASE("an open curve's distance and side: its left is inside, its ends are ends") {
  const PolygonDistance line({{0, 0}, {5, 0}, {10, 0}}, false);
  CHECK_FALSE(line.closed());
  CHECK(line.signed_distance({4, 2}) == doctest::Approx(2.0));
  CHECK(line.signed_distance({4, -3}) == doctest::Approx(-3.0));
  // Beyond an end, the distance is to the end, not to a closing edge.
  CHECK(line.distance({13, 4}) == doctest::Approx(5.0));
  CHECK(line.distance({5, 7}) == doctest::Approx(7.0));
  // At a corner shared by two edges, the side comes from both: outside a convex corner of a CCW arc.
  const PolygonDistance corner({{0, -5}, {5, 0}, {0, 5}}, false);
  CHECK(corner.signed_distance({7, 0}) == doctest::Approx(-2.0));
  CHECK(corner.signed_distance({4, 0}) == doctest::Approx(std::sqrt(0.5)));
  CHECK(corner.signed_distance({5.5, 0.5}) < 0.0);  // nearest the corner itself, beyond both edges
  // Nearest a sharp V's tip from below: beyond both of its edges, so outside, though the tip is reached
  // as an edge's rounded end (a + 1 (b - a) need not be b).
  const PolygonDistance w({{-8.0, 6.0}, {-1.5, 1.2}, {0.0, 8.0}, {1.5, 1.2}, {8.0, 6.0}}, false);
  for (double x : {-0.2, -0.1, 0.0, 0.1, 0.2}) {
    CAPTURE(x);
    CHECK(w.signed_distance({x, 0.8}) < 0.0);
  }
  CHECK(w.signed_distance({-1.5, 3.0}) > 0.0);  // inside the V
  CHECK_THROWS(PolygonDistance({{1, 1}}, false));
}

TEST_CASE("the fitter fits an open run to an open target with the rest of the pattern held, the seams following") {
  for (double bump : {0.3, 0.6}) {
    CAPTURE(bump);
    Model m;
    BumpOperation op(35.0, 145.0, bump);
    const OpReport report = run_operation(m, op, {});
    CAPTURE(report.note);
    // Measured: 0.3 cm converges in 3 steps, 0.6 cm in 7 (the largest gap is last to go, next to the
    // held ends, whose 3D places the new cloth beside them pulls in by about 0.1 cm).
    CHECK(report.converged);
    CHECK(report.iterations >= 2);
    CHECK(report.iterations <= 10);
    CHECK(op.first_error() > 0.1 * bump);
    CHECK(report.error_mean < 0.003 * 8.0);
    CHECK(report.error_max < 0.012 * 8.0);
    // Held: every front outline vertex outside the run, and the run's ends, exactly where they were.
    const Patch& front = m.pattern.patch(0);
    const std::vector<uint8_t> boundary = front.boundary_flags();
    std::vector<uint8_t> in_run(front.num_vertices(), 0);
    for (size_t k = 1; k + 1 < op.run().vertices.size(); ++k) in_run[op.run().vertices[k]] = 1;
    int held = 0, moved = 0;
    for (int32_t v = 0; v < front.num_vertices(); ++v) {
      if (!boundary[v]) continue;
      if (in_run[v]) {
        moved += (front.uv(v) - op.first_uv()[v]).norm() > 0.05;
      } else {
        ++held;
        CHECK(front.uv(v) == op.first_uv()[v]);
      }
    }
    CHECK(held > 50);
    CHECK(moved > 10);
    // The back followed through the seams: still sewable point by point, the same lengths.
    CHECK(m.validity_problem() == "");
    CHECK(m.pattern.max_seam_mismatch() < 1e-6);
    CHECK(m.mesh.max_stretch() <= 0.03 + 1e-6);
  }
}

TEST_CASE("seam partners moved by their seams' frames make a mirrored back the front's mirror image") {
  // One move each way: the back as the declared mirror, and the back following through the seams.
  struct After {
    std::vector<Eigen::Vector2d> front, back;
    double front_moved = 0.0;
  };
  auto after_one_step = [](int32_t mirror) {
    Model m;
    BumpOperation op(20.0, 160.0, 0.6, mirror, 2);  // the first step moves, the second ends
    run_operation(m, op, {});
    After a{m.pattern.patch(0).all_uv(), m.pattern.patch(1).all_uv()};
    for (size_t i = 0; i < a.front.size(); ++i) a.front_moved = std::max(a.front_moved, (a.front[i] - op.first_uv()[i]).norm());
    return a;
  };
  const After declared = after_one_step(1), followed = after_one_step(-1);
  CHECK(declared.front_moved > 0.1);
  double apart = 0.0, mirror_gap = 0.0;
  for (size_t i = 0; i < declared.back.size(); ++i) {
    apart = std::max(apart, (declared.back[i] - followed.back[i]).norm());
    mirror_gap = std::max(mirror_gap, (followed.back[i] - mirrored(followed.front[i])).norm());
  }
  CHECK(apart < 1e-9);
  CHECK(mirror_gap < 1e-9);
}

TEST_CASE("the fitter refuses a run that is not on its patch's outline") {
  Model m = flat_pillow(test::circle(4.0, 60), 0.8);
  fit::OutlineFitter fitter({{0, 0}, {1, 0}}, false, View{}, {}, 8.0);
  fit::FitRun run;
  run.patch = 0;
  run.closed = false;
  const auto boundary = m.pattern.patch(0).boundary_flags();
  int32_t inner = 0;
  while (boundary[inner]) ++inner;
  run.vertices = {m.pattern.patch(0).boundary_loops().front()[0], inner};
  CHECK_THROWS_WITH_AS(fitter.set_run(m, run), doctest::Contains("is not on patch 0's outline"), std::invalid_argument);
  run.vertices = {m.pattern.patch(0).boundary_loops().front()[0]};
  CHECK_THROWS_AS(fitter.set_run(m, run), std::invalid_argument);
  run.patch = 7;
  CHECK_THROWS(fitter.set_run(m, run));
}
