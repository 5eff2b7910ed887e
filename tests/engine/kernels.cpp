#include <doctest/doctest.h>
#include <oneapi/tbb/task_arena.h>

#include "engine/sim/paper_cycle.hpp"
#include "engine/sim/pressure.hpp"
#include "engine/sim/stretch.hpp"
#include "engine/core/error.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

namespace {

// Runs `cycles` paper cycles on a fresh pillow inside an arena of `threads` workers.
SimMesh run_cycles(int threads, bool gauss_seidel, int cycles) {
  Model m = test::pillow(4.0, 0.08);  // about 16k vertices: several TBB chunks per loop
  PaperCycleParams p;
  p.gauss_seidel = gauss_seidel;
  PaperCycleSolver solver(p);
  tbb::task_arena arena(threads);
  arena.execute([&] {
    solver.reset(m.mesh);
    for (int i = 0; i < cycles; ++i) solver.cycle(m.mesh);
  });
  return m.mesh;
}

bool bit_identical(const SimMesh& a, const SimMesh& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}

}  // namespace

TEST_CASE("kernel results are bit-identical for 1 and 2 threads" * doctest::test_suite("concurrent")) {
  for (bool gs : {true, false}) {
    CAPTURE(gs);
    const SimMesh one = run_cycles(1, gs, 40);
    const SimMesh two = run_cycles(2, gs, 40);
    REQUIRE(one.num_vertices() > 4 * kVertexGrain);
    CHECK(bit_identical(one, two));
    // And the cycles did something.
    CHECK(one.volume() > 1.0);
  }
}

TEST_CASE("pressure inflates a closed flat pillow to a positive volume" * doctest::test_suite("concurrent")) {
  Model m = test::pillow(3.0, 0.3);
  CHECK(std::abs(m.mesh.volume()) < 1e-9);
  PaperCycleSolver solver;
  solver.reset(m.mesh);
  const SimStatus st = solver.run(m.mesh, 100000);
  CHECK(st.converged);
  // Two discs of radius a inflate to roughly 0.76 a across and 1.2 x that thick (the Mylar balloon).
  const double v = m.mesh.volume();
  CHECK(v > 0.5 * 3.14159 * 9.0 * 3.0 * 0.5);
  CHECK(v < 3.14159 * 9.0 * 3.0);
}

TEST_CASE("stretch-only holds after convergence" * doctest::test_suite("concurrent")) {
  Model m = test::pillow(3.0, 0.25);
  PaperCycleParams p;
  PaperCycleSolver solver(p);
  solver.reset(m.mesh);
  const SimStatus st = solver.run(m.mesh, 100000);
  REQUIRE(st.converged);
  CHECK(m.mesh.max_stretch() <= p.stretch_limit + 1e-6);
  // Compression is tolerated: some edges end up shorter than their rest length.
  int compressed = 0;
  for (int e = 0; e < m.mesh.num_edges(); ++e) {
    const int a = m.mesh.edge_v0[e], b = m.mesh.edge_v1[e];
    const double len = std::hypot(m.mesh.x[a] - m.mesh.x[b], m.mesh.y[a] - m.mesh.y[b], m.mesh.z[a] - m.mesh.z[b]);
    compressed += len < 0.99 * m.mesh.rest[e];
  }
  CHECK(compressed > m.mesh.num_edges() / 20);
}

TEST_CASE("compressed edges do not pull, stretched ones do" * doctest::test_suite("concurrent")) {
  Model m = test::pillow(2.0, 0.4);
  SimWorkspace ws;
  ws.resize(m.mesh);
  compute_face_geometry(m.mesh, ws);
  // Give every face some area so weights are non-zero (the flat pillow's faces already have area).
  compute_edge_weights(m.mesh, ws);
  for (auto& r : m.mesh.rest) r *= 1.5f;  // everything compressed
  const SimMesh before = m.mesh;
  stretch_iteration(m.mesh, ws, 1.0f);
  stretch_sweep(m.mesh, ws, 1.0f);
  CHECK(bit_identical(before, m.mesh));
  for (auto& r : m.mesh.rest) r /= 1.5f * 1.1f;  // every edge 10% too long
  const double s0 = m.mesh.max_stretch();
  for (int k = 0; k < 50; ++k) stretch_sweep(m.mesh, ws, 1.9f, true);
  CHECK(m.mesh.max_stretch() < s0 - 0.01);  // a uniform shrink is a slow, global mode for local sweeps
}

TEST_CASE("non-finite positions are reported, not propagated" * doctest::test_suite("concurrent")) {
  Model m = test::pillow(2.0, 0.4);
  m.mesh.x[3] = std::numeric_limits<float>::quiet_NaN();
  PaperCycleSolver solver;
  solver.reset(m.mesh);
  CHECK_THROWS_AS(solver.run(m.mesh, 1000), NumericalError);
}
