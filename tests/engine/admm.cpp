// The ADMM solver of the per-triangle stretch limit (engine/sim/admm_solver.hpp): the Mylar balloon at
// two resolutions, resolution independence, agreement with the paper's cycle, thread-count independence,
// the stopping rule on a creeping shape, and warm starts.
#include <doctest/doctest.h>
#include <oneapi/tbb/task_arena.h>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>

#include "engine/sim/admm_solver.hpp"
#include "engine/sim/paper_cycle.hpp"
#include "engine/sim/stretch_projection.hpp"
#include "support/fixtures.hpp"
#include "support/skip.hpp"

using namespace plushie;

namespace {

using Shape = test::PillowShape;
constexpr auto measure = test::measure_pillow;

// Inflates a pillow of cut radius a with the ADMM solver (balloon film unless told otherwise).
Shape inflate(Model& m, AdmmParams params = {}) {
  AdmmSolver s(params);
  s.reset(m.mesh);
  const SimStatus st = s.run(m.mesh, 100000);
  REQUIRE(st.converged);
  CHECK(s.stretch_residual() < params.stretch_residual_tolerance);
  CHECK(st.max_stretch < params.stretch_tolerance + 0.01);
  return measure(m.mesh);
}

}  // namespace

TEST_CASE("ADMM: two discs inflate to the Mylar balloon's proportions at about 3k and 30k vertices") {
  // Paulsen (1994): inflated radius 0.76276 x the cut radius, thickness 1.19814 x the inflated radius.
  const double a = 10.0;
  Model coarse = test::pillow(a, 0.72);
  CHECK(coarse.mesh.num_vertices() > 2500);
  CHECK(coarse.mesh.num_vertices() < 3500);
  const Shape c = inflate(coarse);
  CHECK(c.radius / a == doctest::Approx(0.76276).epsilon(0.03));
  CHECK(c.thickness / c.radius == doctest::Approx(1.19814).epsilon(0.03));

  Model fine = test::pillow(a, 0.23);
  CHECK(fine.mesh.num_vertices() > 25000);
  CHECK(fine.mesh.num_vertices() < 35000);
  const Shape f = inflate(fine);
  CHECK(f.radius / a == doctest::Approx(0.76276).epsilon(0.015));
  CHECK(f.thickness / f.radius == doctest::Approx(1.19814).epsilon(0.015));
  // The seam's bending stiffness keeps it round (measured without it: spread 2.1% at 3k, 1.0% at 30k; with it 1.0% and 0.13%).
  MESSAGE("seam spread " << c.rim_spread << " at 3k, " << f.rim_spread << " at 30k");
  CHECK(c.rim_spread < 0.015);  // 0.72 cm edges: the coarse rim itself is uneven
  CHECK(f.rim_spread < 0.005);
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;  // 200k vertices take about a minute in Release, far longer instrumented
#else
constexpr bool kSanitized = false;
#endif

TEST_CASE("ADMM: the stuffed shape at about 30k and 200k vertices agrees within 0.5% of its size" *
          PLUSHIE_SKIP_UNLESS(!kSanitized, "200k vertices take far longer than CI allows instrumented")) {
  const double a = 10.0;
  Model mid = test::pillow(a, 0.23), big = test::pillow(a, 0.088);
  CHECK(big.mesh.num_vertices() > 150000);
  const Shape s30 = inflate(mid), s200 = inflate(big);
  const double size = s200.radius;
  CHECK(std::abs(s30.radius - s200.radius) < 0.005 * size);
  CHECK(std::abs(s30.thickness - s200.thickness) < 0.005 * size);
  CHECK(std::cbrt(s30.volume) == doctest::Approx(std::cbrt(s200.volume)).epsilon(0.005));
}

TEST_CASE("ADMM and the paper's cycle agree at 2k vertices within the edge limit's own error") {
  // Both allow 3% stretch. The paper's edge-only limit also lets triangles stretch between their edges,
  // so its pillow comes out a few percent larger (docs/solver.md).
  Model a = test::pillow(5.0, 0.42), b = a;
  CHECK(a.mesh.num_vertices() > 1500);
  CHECK(a.mesh.num_vertices() < 2500);
  PaperCycleSolver paper;
  paper.reset(a.mesh);
  REQUIRE(paper.run(a.mesh, 100000).converged);
  AdmmParams fleece;
  fleece.stretch_tolerance = PaperCycleParams{}.stretch_limit;
  const Shape sb = inflate(b, fleece), sa = measure(a.mesh);
  CHECK(sa.radius == doctest::Approx(sb.radius).epsilon(0.06));
  CHECK(sa.thickness == doctest::Approx(sb.thickness).epsilon(0.06));
  CHECK(sa.radius >= sb.radius * 0.995);
}

TEST_CASE("ADMM solves are bit-identical for 1 and 2 threads" * doctest::test_suite("concurrent")) {
  auto solve = [](int threads) {
    Model m = test::pillow(4.0, 0.1);  // about 11k vertices: several chunks per loop
    AdmmParams supernodal;
    supernodal.supernodal_from = 0;  // the project's parallel substitutions, whatever the default size
    AdmmSolver s(supernodal);
    tbb::task_arena arena(threads);
    arena.execute([&] {
      s.reset(m.mesh);
      s.run(m.mesh, 20);
    });
    return m.mesh;
  };
  const SimMesh a = solve(1), b = solve(2);
  CHECK(a.x == b.x);
  CHECK(a.y == b.y);
  CHECK(a.z == b.z);
}

TEST_CASE("two ADMM solvers on two threads at once give the shapes they give one after the other" * doctest::test_suite("concurrent")) {
  // CHOLMOD's serial BLAS is not safe for concurrent calls (CholmodGuard): unguarded, concurrent
  // factorizations corrupted each other ("matrix not positive definite").
  auto solve = [](double radius) {
    Model m = test::pillow(radius, 0.2);
    AdmmSolver s;
    s.reset(m.mesh);
    s.run(m.mesh, 12);
    s.reset(m.mesh, true);  // a second numeric factorization, as a fit step does
    s.run(m.mesh, 12);
    return m.mesh;
  };
  const SimMesh a = solve(3.0), b = solve(3.5);
  SimMesh ca, cb;
  std::thread ta([&] { ca = solve(3.0); }), tb([&] { cb = solve(3.5); });
  ta.join();
  tb.join();
  CHECK(ca.x == a.x);
  CHECK(ca.z == a.z);
  CHECK(cb.x == b.x);
  CHECK(cb.z == b.z);
}

TEST_CASE("ADMM's stopping rule does not stop on a shape that is still creeping") {
  // A pillow that the paper's cycle has only half inflated moves slowly with a tiny pressure step, so a
  // test on how far the shape moved per cycle would call it done; its force imbalance says otherwise.
  Model m = test::pillow(3.0, 0.4);
  PaperCycleParams slow;
  slow.pressure_step = 0.0005;
  PaperCycleSolver creep(slow);
  creep.reset(m.mesh);
  for (int i = 0; i < 200; ++i) creep.cycle(m.mesh);
  const double half_volume = m.mesh.volume();
  AdmmSolver s;
  s.reset(m.mesh);
  CHECK(s.status().residual > 10 * AdmmParams{}.residual_tolerance);
  const SimStatus one = s.run(m.mesh, 4);  // one convergence check (every 4 iterations)
  CHECK_FALSE(one.converged);
  const SimStatus st = s.run(m.mesh, 100000);
  CHECK(st.converged);
  CHECK(st.residual < AdmmParams{}.residual_tolerance);
  CHECK(m.mesh.volume() > 1.5 * half_volume);
}

namespace {
// A cold start of s on m, run to its stuffed shape.
SimStatus stuff(AdmmSolver& s, Model& m) {
  s.reset(m.mesh);
  const SimStatus st = s.run(m.mesh, 100000);
  REQUIRE(st.converged);
  return st;
}
}  // namespace

TEST_CASE("ADMM's settle carries an equilibrium on to its tighter rule or its bound, never past the plain rule") {
  const AdmmParams defaults;
  Model m = test::pillow(5.0, 0.3);
  AdmmSolver s;
  const SimStatus first = stuff(s, m);
  const double volume = m.mesh.volume();
  s.settle();
  CHECK_FALSE(s.status().converged);
  const SimStatus settled = s.run(m.mesh, 100000);
  CHECK(settled.converged);
  CHECK(settled.cycles > first.cycles);
  CHECK(settled.cycles <= first.cycles + defaults.settle_iterations);
  if (settled.cycles < first.cycles + defaults.settle_iterations)
    CHECK(settled.residual < defaults.settle_tolerance * defaults.residual_tolerance);
  CHECK(settled.residual < first.residual);
  CHECK(m.mesh.volume() == doctest::Approx(volume).epsilon(0.01));
  // A bound of four iterations: one check, and it stops there.
  AdmmParams short_settle;
  short_settle.settle_iterations = 4;
  Model n = test::pillow(5.0, 0.3);
  AdmmSolver t(short_settle);
  const int64_t cycles = stuff(t, n).cycles;
  t.settle();
  const SimStatus bounded = t.run(n.mesh, 100000);
  CHECK(bounded.converged);
  CHECK(bounded.cycles == cycles + 4);
  // The next equilibrium is judged by the plain rule again.
  for (auto& r : n.mesh.rest) r *= 1.01f;
  t.reset(n.mesh, true);
  const SimStatus warm = t.run(n.mesh, 100000);
  CHECK(warm.converged);
  CHECK(warm.residual >= defaults.settle_tolerance * defaults.residual_tolerance);
}

TEST_CASE("ADMM ends an equilibrium whose force imbalance has stopped falling near its tolerance (the plateau rule)") {
  // Where the imbalance keeps falling to the tolerance, the rule never fires: the same iterations, the
  // same shape as without it.
  AdmmParams off;
  off.plateau_iterations = 0;
  Model a = test::pillow(5.0, 0.3), b = test::pillow(5.0, 0.3);
  AdmmSolver with_rule, without_rule(off);
  const SimStatus ra = stuff(with_rule, a), rb = stuff(without_rule, b);
  CHECK(ra.cycles == rb.cycles);
  CHECK(a.mesh.x == b.mesh.x);
  // A tolerance the cloth cannot reach (its imbalance flattens out far above it): with the plateau
  // admitted at any level the solve ends converged once the imbalance has not fallen by 2% for the
  // plateau's iterations; without the rule it runs to its guard.
  AdmmParams unreachable;
  unreachable.residual_tolerance = 1e-9;
  unreachable.stretch_residual_tolerance = 1.0;
  unreachable.plateau_tolerance = 1e12;
  unreachable.plateau_iterations = 40;
  unreachable.max_iterations = 3000;
  Model c = test::pillow(5.0, 0.3);
  AdmmSolver plateau(unreachable);
  plateau.reset(c.mesh);
  const SimStatus rc = plateau.run(c.mesh, 100000);
  CHECK(rc.converged);
  CHECK(rc.cycles >= 40);
  CHECK(rc.cycles < unreachable.max_iterations);
  unreachable.plateau_iterations = 0;
  Model d = test::pillow(5.0, 0.3);
  AdmmSolver guard(unreachable);
  guard.reset(d.mesh);
  const SimStatus rd = guard.run(d.mesh, 100000);
  CHECK_FALSE(rd.converged);
  CHECK(rd.exhausted);
  CHECK(rd.cycles >= unreachable.max_iterations);
}

TEST_CASE("ADMM warm starts: a small change of the pattern reaches its new equilibrium in a few iterations") {
  Model m = test::pillow(5.0, 0.3);
  AdmmSolver s;
  const SimStatus cold = stuff(s, m);
  const double v0 = m.mesh.volume();
  for (auto& r : m.mesh.rest) r *= 1.01f;  // a fit step: the cloth 1% larger
  s.reset(m.mesh, true);
  const SimStatus warm = s.run(m.mesh, 100000);
  REQUIRE(warm.converged);
  CHECK(warm.cycles * 3 < cold.cycles);
  CHECK(m.mesh.volume() > v0 * 1.02);  // about 1.01^3 larger
  // The warm reset sums the new system matrix in place: the same equilibrium as a fresh solver's.
  Model fresh = test::pillow(5.0, 0.3);
  for (auto& r : fresh.mesh.rest) r *= 1.01f;
  AdmmSolver again;
  again.reset(fresh.mesh);
  REQUIRE(again.run(fresh.mesh, 100000).converged);
  CHECK(m.mesh.volume() == doctest::Approx(fresh.mesh.volume()).epsilon(0.005));
}

TEST_CASE("ADMM carries the stress over a new topology: the stuffed shape's faces renumbered restart at equilibrium") {
  Model m = test::pillow(5.0, 0.4);
  AdmmSolver s;
  s.reset(m.mesh);
  REQUIRE(s.run(m.mesh, 100000).converged);
  // The same surface with its faces in reverse order (what a remesh looks like to the solver), each
  // face's origin the face it was; rest lengths and seams kept.
  SimMesh renumbered = m.mesh;
  const int32_t nf = m.mesh.num_faces();
  std::reverse(renumbered.tri.begin(), renumbered.tri.end());
  renumbered.build_topology();
  renumbered.seam.assign(renumbered.num_edges(), 0);
  for (int32_t e = 0; e < m.mesh.num_edges(); ++e) {
    const int32_t to = renumbered.find_edge(m.mesh.edge_v0[e], m.mesh.edge_v1[e]);
    REQUIRE(to >= 0);
    renumbered.rest[to] = m.mesh.rest[e];
    renumbered.seam[to] = m.mesh.seam[e];
  }
  SimMesh cold = renumbered;
  renumbered.face_origin.resize(nf);
  for (int32_t f = 0; f < nf; ++f) renumbered.face_origin[f] = nf - 1 - f;
  s.reset(renumbered, true);
  CHECK(renumbered.face_origin.empty());  // consumed
  const SimStatus carried = s.run(renumbered, 100000);
  AdmmSolver fresh;
  fresh.reset(cold);
  const SimStatus rebuilt = fresh.run(cold, 100000);
  REQUIRE(carried.converged);
  REQUIRE(rebuilt.converged);
  MESSAGE("iterations: " << carried.cycles << " with the stress carried over, " << rebuilt.cycles << " without");
  CHECK(carried.cycles * 4 < rebuilt.cycles);
  CHECK(renumbered.volume() == doctest::Approx(m.mesh.volume()).epsilon(0.002));
  CHECK(cold.volume() == doctest::Approx(m.mesh.volume()).epsilon(0.005));
}

TEST_CASE("ADMM carries a stored stress into a fresh solver: the next operation's first equilibrium restarts at equilibrium") {
  Model m = test::pillow(5.0, 0.4);
  AdmmSolver s;
  s.reset(m.mesh);
  REQUIRE(s.run(m.mesh, 100000).converged);
  s.store_stress(m.mesh);
  const int32_t nf = m.mesh.num_faces();
  REQUIRE(m.mesh.face_stress.size() == 9 * static_cast<size_t>(nf));
  // Faces renumbered, as an operation's new topology is; a fresh solver, as the next operation's runner has.
  SimMesh next = m.mesh;
  std::reverse(next.tri.begin(), next.tri.end());
  next.build_topology();
  next.seam.assign(next.num_edges(), 0);
  for (int32_t e = 0; e < m.mesh.num_edges(); ++e) {
    const int32_t to = next.find_edge(m.mesh.edge_v0[e], m.mesh.edge_v1[e]);
    REQUIRE(to >= 0);
    next.rest[to] = m.mesh.rest[e];
    next.seam[to] = m.mesh.seam[e];
  }
  SimMesh cold = next;
  cold.face_stress.clear();
  next.face_origin.resize(nf);
  for (int32_t f = 0; f < nf; ++f) next.face_origin[f] = nf - 1 - f;
  AdmmSolver carried_solver, cold_solver;
  carried_solver.reset(next);
  CHECK(next.face_stress.empty());  // consumed
  cold_solver.reset(cold);
  const SimStatus carried = carried_solver.run(next, 100000);
  const SimStatus rebuilt = cold_solver.run(cold, 100000);
  REQUIRE(carried.converged);
  REQUIRE(rebuilt.converged);
  MESSAGE("iterations: " << carried.cycles << " with the stored stress, " << rebuilt.cycles << " without");
  CHECK(carried.cycles * 3 < rebuilt.cycles);
  CHECK(next.volume() == doctest::Approx(m.mesh.volume()).epsilon(0.002));
  // A stored stress without a face map (a topology it was not stored on) is not read.
  SimMesh unmapped = cold;
  unmapped.face_stress = m.mesh.face_stress;
  AdmmSolver plain;
  plain.reset(unmapped);
  CHECK(plain.run(unmapped, 100000).cycles == rebuilt.cycles);
}

TEST_CASE("ADMM's over-relaxation reaches the same stuffed shape from a flat pattern in fewer iterations") {
  Model plain = test::pillow(10.0, 0.88), relaxed = plain;
  AdmmParams one;
  one.over_relaxation = 1.0;
  AdmmSolver a(one), b;  // b: the default, 1.5
  a.reset(plain.mesh);
  b.reset(relaxed.mesh);
  const SimStatus sa = a.run(plain.mesh, 100000), sb = b.run(relaxed.mesh, 100000);
  REQUIRE(sa.converged);
  REQUIRE(sb.converged);
  MESSAGE("iterations: " << sa.cycles << " plain, " << sb.cycles << " over-relaxed");
  CHECK(sb.cycles * 5 < sa.cycles * 4);  // measured 96 and 68
  const Shape p = measure(plain.mesh), r = measure(relaxed.mesh);
  CHECK(r.radius == doctest::Approx(p.radius).epsilon(0.003));
  CHECK(r.thickness == doctest::Approx(p.thickness).epsilon(0.005));
}

namespace {

// A flat two-sided pattern cut from a five-armed star (arms 1.6 x the crotches' radius), as create cuts
// it for a star stroke (1 / 0.763 larger than the stroke, CreateParams::inflated_size).
Model flat_star(double edge_length) {
  constexpr double cut = 1.0 / 0.763;
  Polyline2 star;
  for (int i = 0; i < 200; ++i) {
    const double a = 2 * std::numbers::pi * i / 200;
    const double r = cut * 8.0 * (1.0 + 0.3 * std::cos(5 * a));
    star.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return flat_pillow(star, cut * edge_length);
}

struct Extent {
  double x, y, z, volume;
};
Extent extent(const SimMesh& m) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = -lo;
  for (int32_t v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector3d p(m.x[v], m.y[v], m.z[v]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {hi.x() - lo.x(), hi.y() - lo.y(), hi.z() - lo.z(), m.volume()};
}

}  // namespace

TEST_CASE("ADMM's residual balancing softens rho where the stress lags the stretch, and reaches the same shape" *
          PLUSHIE_SKIP_UNLESS(!kSanitized, "the 30k star's solves take minutes instrumented")) {
  // A star's wrinkled crotches: the imbalance lags the stretch residual, rho is softened once.
  Model fixed = flat_star(0.12), balanced = fixed;
  REQUIRE(fixed.mesh.num_vertices() > 20000);
  AdmmParams off;
  off.rho_soft = 1.0;
  AdmmSolver a(off), b;
  a.reset(fixed.mesh);
  b.reset(balanced.mesh);
  const SimStatus sa = a.run(fixed.mesh, 100000), sb = b.run(balanced.mesh, 100000);
  REQUIRE(sa.converged);
  REQUIRE(sb.converged);
  MESSAGE("star: " << sa.cycles << " iterations at a fixed rho, " << sb.cycles << " balanced");
  CHECK(a.rho_factor() == 1.0);
  CHECK(b.rho_factor() == AdmmParams{}.rho_soft);
  CHECK_FALSE(b.rho_swung());
  CHECK(sb.cycles < sa.cycles);
  const Extent ea = extent(fixed.mesh), eb = extent(balanced.mesh);
  const double size = std::max(ea.x, ea.y);
  CHECK(std::abs(ea.x - eb.x) < 0.005 * size);
  CHECK(std::abs(ea.y - eb.y) < 0.005 * size);
  CHECK(std::abs(ea.z - eb.z) < 0.005 * size);
  CHECK(std::cbrt(eb.volume) == doctest::Approx(std::cbrt(ea.volume)).epsilon(0.005));

  // The same star solved first on a mesh too small to soften (create's coarse level): it meets the rule
  // and keeps rho there; the finer mesh after it starts softened, without the second factorization, and
  // reaches the same shape.
  Model coarse = flat_star(0.36), fine = flat_star(0.12);
  REQUIRE(coarse.mesh.num_vertices() < AdmmParams{}.supernodal_from);
  AdmmSolver c;
  c.reset(coarse.mesh);
  REQUIRE(c.run(coarse.mesh, 100000).converged);
  CHECK(c.stress_lagged());
  CHECK(c.rho_factor() == 1.0);
  c.reset(fine.mesh, true);
  CHECK(c.rho_factor() == AdmmParams{}.rho_soft);
  REQUIRE(c.run(fine.mesh, 100000).converged);
  const Extent ec = extent(fine.mesh);
  CHECK(std::abs(ea.x - ec.x) < 0.005 * size);
  CHECK(std::abs(ea.z - ec.z) < 0.005 * size);
  CHECK(std::cbrt(ec.volume) == doctest::Approx(std::cbrt(ea.volume)).epsilon(0.005));

  // A taut pillow's residuals stay balanced: its rho is left alone.
  Model disc = test::pillow(10.0, 0.23);
  AdmmSolver d;
  d.reset(disc.mesh);
  REQUIRE(d.run(disc.mesh, 100000).converged);
  CHECK(d.rho_factor() == 1.0);
  CHECK_FALSE(d.stress_lagged());
}

TEST_CASE("ADMM takes back a softened rho that swings, and still reaches the stuffed shape") {
  // Softened at once and far too soft (0.3 x, where 0.5 x is the pillow's edge of stability): the stretch
  // grows, rho goes back, and the shape is the fixed rho's.
  Model fixed = test::pillow(10.0, 0.3), swung = fixed;
  REQUIRE(fixed.mesh.num_vertices() > 10000);
  AdmmParams off, harsh;
  off.rho_soft = 1.0;
  harsh.rho_balance = 0.0;
  harsh.rho_soft = 0.3;
  AdmmSolver a(off), b(harsh);
  a.reset(fixed.mesh);
  b.reset(swung.mesh);
  const SimStatus sa = a.run(fixed.mesh, 100000), sb = b.run(swung.mesh, 100000);
  REQUIRE(sa.converged);
  REQUIRE(sb.converged);
  MESSAGE("pillow: " << sa.cycles << " iterations at a fixed rho, " << sb.cycles << " softened and taken back");
  CHECK(b.rho_swung());
  CHECK(b.rho_factor() == 1.0);
  const Shape p = measure(fixed.mesh), q = measure(swung.mesh);
  CHECK(q.radius == doctest::Approx(p.radius).epsilon(0.005));
  CHECK(q.thickness == doctest::Approx(p.thickness).epsilon(0.01));
  // A later warm equilibrium of the same cloth does not soften again.
  b.reset(swung.mesh, true);
  REQUIRE(b.run(swung.mesh, 100000).converged);
  CHECK(b.rho_factor() == 1.0);
}

TEST_CASE("ADMM on the factor rounded to float reaches the doubles' stuffed shape in the same iterations") {
  Model doubles = test::pillow(10.0, 0.5), rounded = doubles;
  // The supernodal factor at this size too (by default it starts at 10k free vertices).
  AdmmParams exact, rounded_params;
  exact.supernodal_from = rounded_params.supernodal_from = 0;
  exact.rounded_factor = false;
  AdmmSolver a(exact), b(rounded_params);  // b: the default, rounded
  a.reset(doubles.mesh);
  b.reset(rounded.mesh);
  const SimStatus sa = a.run(doubles.mesh, 100000), sb = b.run(rounded.mesh, 100000);
  REQUIRE(sa.converged);
  REQUIRE(sb.converged);
  CHECK(sb.cycles == sa.cycles);
  // Solving with the rounded factor alone moves the shape by about 1% (a float factor's own fixed point);
  // solving for the correction of the last iterate leaves it where the doubles put it.
  double worst = 0.0;
  for (int32_t v = 0; v < doubles.mesh.num_vertices(); ++v)
    worst = std::max({worst, std::abs(double(doubles.mesh.x[v]) - rounded.mesh.x[v]),
                      std::abs(double(doubles.mesh.y[v]) - rounded.mesh.y[v]),
                      std::abs(double(doubles.mesh.z[v]) - rounded.mesh.z[v])});
  MESSAGE("largest vertex difference " << worst << " cm on a 7.6 cm pillow");
  CHECK(worst < 3e-3);  // measured 7.6e-4
  CHECK(b.uses_rounded_factor());
  CHECK_FALSE(a.uses_rounded_factor());
  // A rounded factor that falls short of the limit hands over to the doubles after its first solve, and
  // the solve still reaches the doubles' shape.
  Model strict = test::pillow(10.0, 0.5);
  AdmmParams no_slack = rounded_params;
  no_slack.rounded_shortfall_limit = 0.0;
  AdmmSolver c(no_slack);
  c.reset(strict.mesh);
  const SimStatus sc = c.run(strict.mesh, 100000);
  REQUIRE(sc.converged);
  CHECK_FALSE(c.uses_rounded_factor());
  CHECK(sc.cycles == sa.cycles);
  CHECK(measure(strict.mesh).radius == doctest::Approx(measure(doubles.mesh).radius).epsilon(1e-4));
}

namespace {

// The 4k pillow after 20 iterations with at most `lanes` faces at once in the face pass.
SimMesh solve_with_lanes(int lanes) {
  Model m = test::pillow(4.0, 0.1);
  AdmmParams params;
  params.supernodal_from = 0;
  params.max_lanes = lanes;
  AdmmSolver s(params);
  s.reset(m.mesh);
  s.run(m.mesh, 20);
  REQUIRE(s.face_lanes() == lanes);
  return m.mesh;
}

void check_same_bits_as_two_lanes(int lanes) {
  const SimMesh two = solve_with_lanes(2);
  const SimMesh wide = solve_with_lanes(lanes);
  CHECK(wide.x == two.x);
  CHECK(wide.y == two.y);
  CHECK(wide.z == two.z);
}

}  // namespace

TEST_CASE("ADMM's face pass gives the same bits four faces at a time (AVX2) as two" *
          PLUSHIE_SKIP_UNLESS(AdmmSolver::available_face_lanes() >= 4, "this build or processor has no AVX2 face pass")) {
  check_same_bits_as_two_lanes(4);
}

TEST_CASE("ADMM's face pass gives the same bits eight faces at a time (AVX-512) as two" *
          PLUSHIE_SKIP_UNLESS(AdmmSolver::available_face_lanes() >= 8, "this build or processor has no AVX-512 face pass")) {
  check_same_bits_as_two_lanes(8);
}

TEST_CASE("ADMM with pins: the supernodal path's residual form lands where the simplicial path's right-hand side does") {
  // The supernodal path solves for the correction of x from a residual that sees every corner, pinned
  // ones included; the simplicial path moves the pinned vertices' couplings to the right-hand side.
  auto solve = [](int32_t supernodal_from) {
    Model m = test::pillow(3.0, 0.4);
    m.mesh.pinned[0] = 1;
    m.mesh.pinned[7] = 1;
    AdmmParams params;
    params.supernodal_from = supernodal_from;
    AdmmSolver s(params);
    s.reset(m.mesh);
    const SimStatus st = s.run(m.mesh, 5000);
    CHECK(st.converged);
    return m.mesh;
  };
  const Model start = test::pillow(3.0, 0.4);
  const SimMesh a = solve(0), b = solve(1 << 30);
  CHECK(a.x[0] == start.mesh.x[0]);
  CHECK(a.y[7] == start.mesh.y[7]);
  double worst = 0.0;
  for (int32_t v = 0; v < a.num_vertices(); ++v)
    worst = std::max(worst, double(std::hypot(a.x[v] - b.x[v], a.y[v] - b.y[v], a.z[v] - b.z[v])));
  CHECK(worst < 1e-5 * 3.0);  // measured 2.5e-7
  CHECK(a.volume() > 1.0);
}

TEST_CASE("ADMM holds pinned vertices where they are") {
  Model m = test::pillow(3.0, 0.4);
  m.mesh.pinned[0] = 1;
  m.mesh.pinned[7] = 1;
  const float x0 = m.mesh.x[0], y7 = m.mesh.y[7];
  AdmmSolver s;
  s.reset(m.mesh);
  s.run(m.mesh, 50);
  CHECK(m.mesh.x[0] == x0);
  CHECK(m.mesh.y[7] == y7);
  CHECK(m.mesh.volume() > 1.0);  // the rest inflated around them

  Model all = test::pillow(3.0, 0.4);  // nothing free: nothing moves, nothing to factor
  std::fill(all.mesh.pinned.begin(), all.mesh.pinned.end(), uint8_t{1});
  const std::vector<float> before = all.mesh.z;
  AdmmSolver none;
  none.reset(all.mesh);
  none.run(all.mesh, 8);
  CHECK(all.mesh.z == before);
}

TEST_CASE("the stretch projection equals clamping the singular values of an SVD, near-isotropic ones too") {
  using M32 = Eigen::Matrix<double, 3, 2>;
  const auto reference = [](const M32& w, double smax) {
    Eigen::JacobiSVD<M32> svd(w, Eigen::ComputeThinU | Eigen::ComputeThinV);
    Eigen::Vector2d sv = svd.singularValues();
    for (int i = 0; i < 2; ++i) sv[i] = std::min(sv[i], smax);
    return M32(svd.matrixU() * sv.asDiagonal() * svd.matrixV().transpose());
  };
  const auto project = [](const M32& w, double smax) {
    double w0[3], w1[3], z0[3], z1[3];
    for (int d = 0; d < 3; ++d) {
      w0[d] = w(d, 0);
      w1[d] = w(d, 1);
    }
    clamp_stretch(w0, w1, smax, z0, z1);
    M32 z;
    for (int d = 0; d < 3; ++d) {
      z(d, 0) = z0[d];
      z(d, 1) = z1[d];
    }
    return z;
  };
  // w = U diag(s1, s2) V^T with chosen singular values around the limit 1.03.
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss;
  const auto with_singular_values = [&](double s1, double s2) {
    M32 a;
    for (int i = 0; i < 6; ++i) a.data()[i] = gauss(rng);
    Eigen::HouseholderQR<M32> qr(a);
    const M32 U = qr.householderQ() * M32::Identity();
    const double t = gauss(rng);
    Eigen::Matrix2d V;
    V << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
    return M32(U * Eigen::Vector2d(s1, s2).asDiagonal() * V.transpose());
  };
  const double smax = 1.03;
  const std::vector<std::pair<double, double>> cases = {
      {0.5, 0.2},  {1.02, 1.0},  {1.2, 0.7},  {1.2, 1.03},          {1.5, 1.1},         {1.1, 1.1},
      {2.0, 0.0},  {1.03, 1.03}, {0.0, 0.0},  {1.1, 1.1 * (1 - 1e-9)}, {1.03 * (1 + 1e-12), 1.0}, {3.0, 2.9}};
  for (const auto& c : cases) {
    const double s1 = c.first, s2 = c.second;  // named copies: clang 14 cannot capture structured bindings
    CAPTURE(s1);
    CAPTURE(s2);
    for (int rep = 0; rep < 20; ++rep) {
      const M32 w = with_singular_values(s1, s2);
      const M32 z = project(w, smax);
      CHECK((z - reference(w, smax)).norm() <= 1e-12 * std::max(1.0, w.norm()));
      // The result lies in the allowed set.
      CHECK(Eigen::JacobiSVD<M32>(z).singularValues()[0] <= smax * (1 + 1e-12));
    }
  }
}

TEST_CASE("the two-lane stretch projection gives each face the bits of the one-face projection") {
  // The face pass projects two faces at once (Vec2 lanes); a face's result must not depend on whether it
  // was paired, nor on the case its neighbour in the other lane falls in.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1.2, 1.2);
  std::uniform_int_distribution<int> pick(0, 4);
  const double smax = 1.03;
  const auto sample = [&](double w0[3], double w1[3]) {
    const int kind = pick(rng);
    for (int d = 0; d < 3; ++d) {
      w0[d] = uni(rng);
      w1[d] = uni(rng);
    }
    if (kind == 1)  // slack
      for (int d = 0; d < 3; ++d) {
        w0[d] *= 0.3;
        w1[d] *= 0.3;
      }
    if (kind == 2) {  // isotropic, above the limit
      w0[0] = 1.2, w0[1] = 0, w0[2] = 0;
      w1[0] = 0, w1[1] = 1.2, w1[2] = 0;
    }
    if (kind == 3) {  // exactly at the limit in one direction
      w0[0] = smax, w0[1] = 0, w0[2] = 0;
      w1[0] = 0, w1[1] = 0.5, w1[2] = 0;
    }
  };
  for (int rep = 0; rep < 2000; ++rep) {
    double a0[3], a1[3], b0[3], b1[3];
    sample(a0, a1);
    sample(b0, b1);
    Vec2 v0[3], v1[3], z0[3], z1[3];
    for (int d = 0; d < 3; ++d) {
      v0[d] = Vec2{a0[d], b0[d]};
      v1[d] = Vec2{a1[d], b1[d]};
    }
    clamp_stretch_lanes(v0, v1, smax, z0, z1);
    double ra0[3], ra1[3], rb0[3], rb1[3], sa0[3], sa1[3];
    clamp_stretch(a0, a1, smax, ra0, ra1);
    clamp_stretch(b0, b1, smax, rb0, rb1);
    clamp_stretch_lanes<double>(a0, a1, smax, sa0, sa1);
    for (int d = 0; d < 3; ++d) {
      // Lanes read out as doubles (a vector's element cannot bind to doctest's reference under clang).
      CHECK(double(z0[d][0]) == ra0[d]);
      CHECK(double(z1[d][0]) == ra1[d]);
      CHECK(double(z0[d][1]) == rb0[d]);
      CHECK(double(z1[d][1]) == rb1[d]);
      CHECK(sa0[d] == ra0[d]);
      CHECK(sa1[d] == ra1[d]);
    }
  }
}

