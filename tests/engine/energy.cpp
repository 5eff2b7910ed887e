#include <doctest/doctest.h>
#include <oneapi/tbb/task_arena.h>

#include "engine/sim/energy_solver.hpp"
#include "engine/sim/paper_cycle.hpp"
#include "engine/sim/tension_field.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

namespace {

using Shape = test::PillowShape;
constexpr auto measure = test::measure_pillow;

std::vector<double> positions(const SimMesh& m) {
  std::vector<double> x;
  for (int v = 0; v < m.num_vertices(); ++v) x.insert(x.end(), {m.x[v], m.y[v], m.z[v]});
  return x;
}

}  // namespace

TEST_CASE("tension-field gradient matches finite differences") {
  Model m = test::pillow(2.0, 0.5);
  PaperCycleSolver inflate;
  inflate.reset(m.mesh);
  inflate.run(m.mesh, 300);  // a curved, partly stretched state
  for (auto& r : m.mesh.rest) r *= 0.98f;  // make sure some triangles are over their limit
  TriangleRest rest;
  rest.build(m.mesh);
  TensionFieldParams p;
  p.stiffness = 50.0;
  std::vector<double> x = positions(m.mesh), g, scratch, g2;
  tension_field_energy(m.mesh, rest, p, x, g, scratch);
  for (int k : {3, 100, 257, 3 * m.mesh.num_vertices() - 2}) {
    const double h = 1e-6;
    std::vector<double> xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    const double fd = (tension_field_energy(m.mesh, rest, p, xp, g2, scratch) -
                       tension_field_energy(m.mesh, rest, p, xm, g2, scratch)) / (2 * h);
    CAPTURE(k);
    CHECK(g[k] == doctest::Approx(fd).epsilon(1e-4).scale(1.0));
  }
}

TEST_CASE("tension-field solves are bit-identical for 1 and 2 threads" * doctest::test_suite("concurrent")) {
  auto solve = [](int threads) {
    Model m = test::pillow(4.0, 0.1);  // about 11k vertices: several chunks per loop
    EnergySolver s;
    tbb::task_arena arena(threads);
    arena.execute([&] {
      s.reset(m.mesh);
      s.run(m.mesh, 60);
    });
    return m.mesh;
  };
  const SimMesh a = solve(1), b = solve(2);
  CHECK(a.x == b.x);
  CHECK(a.y == b.y);
  CHECK(a.z == b.z);
}

TEST_CASE("two discs inflate to the Mylar balloon's proportions (about 3k vertices)") {
  // Paulsen (1994): inflated radius 0.76276 x the cut radius, thickness 1.19814 x the inflated radius.
  const double a = 10.0;
  Model m = test::pillow(a, 0.72);
  CHECK(m.mesh.num_vertices() > 2500);
  CHECK(m.mesh.num_vertices() < 3500);
  EnergySolver s;  // balloon film: no stretch tolerance
  s.reset(m.mesh);
  const SimStatus st = s.run(m.mesh, 100000);
  REQUIRE(st.converged);
  const Shape sh = measure(m.mesh);
  // The polygon inscribed in the cut circle is slightly smaller than the circle.
  CHECK(sh.radius / a == doctest::Approx(0.76276).epsilon(0.03));
  CHECK(sh.thickness / sh.radius == doctest::Approx(1.19814).epsilon(0.03));
  CHECK(st.max_stretch < 0.01);
  CHECK(m.mesh.max_stretch() < 0.01);  // no edge is longer than its pattern edge by more than 1%
}

TEST_CASE("the residual rule does not stop on a shape that is still creeping") {
  // A pillow that the paper's cycle has only half inflated moves slowly with a tiny pressure step, so a
  // test on how far the shape moved per cycle would call it done; its force imbalance says otherwise.
  Model m = test::pillow(3.0, 0.4);
  PaperCycleParams slow;
  slow.pressure_step = 0.0005;
  PaperCycleSolver creep(slow);
  creep.reset(m.mesh);
  for (int i = 0; i < 200; ++i) creep.cycle(m.mesh);
  EnergySolver s;
  s.reset(m.mesh);
  const double creeping = s.residual(m.mesh);
  CHECK(creeping > 10 * EnergyParams{}.residual_tolerance);
  CHECK_FALSE(s.status().converged);
  const SimStatus st = s.run(m.mesh, 100000);
  CHECK(st.converged);
  CHECK(s.residual(m.mesh) < 2 * EnergyParams{}.residual_tolerance);  // floats written back: close to it
}

TEST_CASE("the paper's cycle and the tension field agree on a pillow within the edge limit's error") {
  // Both allow 3% stretch. The paper's edge-only limit also lets triangles stretch between their edges,
  // so its pillow comes out a few percent larger than the per-triangle limit's.
  Model a = test::pillow(5.0, 0.45), b = a;
  PaperCycleSolver paper;
  paper.reset(a.mesh);
  REQUIRE(paper.run(a.mesh, 100000).converged);
  EnergyParams fleece;
  fleece.stretch_tolerance = PaperCycleParams{}.stretch_limit;
  EnergySolver tf(fleece);
  tf.reset(b.mesh);
  REQUIRE(tf.run(b.mesh, 100000).converged);
  const Shape sa = measure(a.mesh), sb = measure(b.mesh);
  CHECK(sa.radius == doctest::Approx(sb.radius).epsilon(0.06));
  CHECK(sa.thickness == doctest::Approx(sb.thickness).epsilon(0.06));
  CHECK(sa.radius >= sb.radius * 0.995);
}
