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

// A regular tetrahedron about the origin, faces counter-clockwise seen from outside: corners (1, 1, 1),
// (1, -1, -1), (-1, 1, -1), (-1, -1, 1); every edge 2 sqrt 2 long, every face 2 sqrt 3 in area, every
// rest length the edge's length times rest_scale.
SimMesh tetrahedron(float rest_scale) {
  SimMesh m;
  m.x = {1, 1, -1, -1};
  m.y = {1, -1, 1, -1};
  m.z = {1, -1, -1, 1};
  m.tri = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  m.build_topology();
  for (float& r : m.rest) r *= rest_scale;
  return m;
}

}  // namespace

TEST_CASE("on a hand-built tetrahedron, pressure and stretch move each corner by the equations' exact amounts") {
  SimWorkspace ws;
  SUBCASE("equation 1: each corner moves alpha / (3 sqrt 3) of its position outwards") {
    // A corner's three faces sum to A n = 2 v (the fourth face's A n is -2 v, and a closed surface's sum
    // is 0), over a total area of 6 sqrt 3.
    SimMesh m = tetrahedron(1.0f);
    REQUIRE(m.volume() == doctest::Approx(8.0 / 3.0));
    CHECK(m.num_edges() == 6);
    ws.resize(m);
    compute_face_geometry(m, ws);
    for (int f = 0; f < 4; ++f) CHECK(ws.face_area[f] == doctest::Approx(2 * std::sqrt(3.0)).epsilon(1e-6));
    const float alpha = 0.3f;
    apply_pressure(m, ws, alpha);
    const double grow = 1.0 + alpha / (3.0 * std::sqrt(3.0));
    const float corner[4][3] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
    for (int v = 0; v < 4; ++v) {
      CHECK(m.x[v] == doctest::Approx(grow * corner[v][0]).epsilon(1e-6));
      CHECK(m.y[v] == doctest::Approx(grow * corner[v][1]).epsilon(1e-6));
      CHECK(m.z[v] == doctest::Approx(grow * corner[v][2]).epsilon(1e-6));
    }
  }
  SUBCASE("equations 2-3: every edge 10% over its rest length pulls each corner 2/3 x 0.1/1.1 inwards") {
    // Equal weights: a corner moves beta / 3 x sum over its edges of 0.5 (o - v)(1 - l / len), and the
    // three other corners sum to -v.
    SimMesh m = tetrahedron(1.0f / 1.1f);
    ws.resize(m);
    compute_face_geometry(m, ws);
    compute_edge_weights(m, ws);
    for (int v = 0; v < 4; ++v) CHECK(ws.vertex_wsum[v] == doctest::Approx(3 * 4 * std::sqrt(3.0)).epsilon(1e-6));
    stretch_iteration(m, ws, 1.0f);
    const double shrink = 1.0 - (2.0 / 3.0) * (0.1 / 1.1);
    CHECK(m.x[0] == doctest::Approx(shrink).epsilon(1e-6));
    CHECK(m.y[1] == doctest::Approx(-shrink).epsilon(1e-6));
    CHECK(m.z[3] == doctest::Approx(shrink).epsilon(1e-6));
  }
  SUBCASE("equation 3: edges shorter than their rest length do not move anything") {
    SimMesh m = tetrahedron(1.1f);
    const SimMesh before = m;
    ws.resize(m);
    compute_face_geometry(m, ws);
    compute_edge_weights(m, ws);
    stretch_iteration(m, ws, 1.0f);
    CHECK(bit_identical(m, before));
    stretch_sweep(m, ws, 1.0f);
    CHECK(bit_identical(m, before));
  }
  SUBCASE("a pinned corner stays where it is under both") {
    SimMesh m = tetrahedron(1.0f / 1.1f);
    m.pinned[2] = 1;
    ws.resize(m);
    compute_face_geometry(m, ws);
    apply_pressure(m, ws, 0.3f);
    compute_face_geometry(m, ws);
    compute_edge_weights(m, ws);
    stretch_iteration(m, ws, 1.0f);
    CHECK(m.x[2] == -1.0f);
    CHECK(m.y[2] == 1.0f);
    CHECK(m.z[2] == -1.0f);
    CHECK(m.x[0] != 1.0f);
  }
}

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
