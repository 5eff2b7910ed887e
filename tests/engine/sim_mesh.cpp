#include "engine/core/sim_mesh.hpp"

#include <doctest/doctest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <set>

#include "engine/geom/surface_smoothing.hpp"

namespace {

plushie::SimMesh tetrahedron() {
  plushie::SimMesh m;
  m.x = {0, 1, 0, 0};
  m.y = {0, 0, 1, 0};
  m.z = {0, 0, 0, 1};
  // outward: CCW seen from outside
  m.tri = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  m.build_topology();
  return m;
}

}  // namespace

TEST_CASE("build_topology finds unique edges with both faces") {
  const auto m = tetrahedron();
  CHECK(m.num_edges() == 6);
  for (int e = 0; e < m.num_edges(); ++e) {
    CHECK(m.edge_v0[e] < m.edge_v1[e]);
    CHECK(m.edge_f0[e] >= 0);
    CHECK(m.edge_f1[e] >= 0);
    CHECK(m.edge_f0[e] != m.edge_f1[e]);
  }
}

TEST_CASE("CSR adjacency lists every incident face and edge once") {
  const auto m = tetrahedron();
  for (int v = 0; v < m.num_vertices(); ++v) {
    CHECK(m.vf_offset[v + 1] - m.vf_offset[v] == 3);
    CHECK(m.ve_offset[v + 1] - m.ve_offset[v] == 3);
    for (int k = m.vf_offset[v]; k < m.vf_offset[v + 1]; ++k) {
      const auto& t = m.tri[m.vf_face[k]];
      CHECK((t[0] == v || t[1] == v || t[2] == v));
    }
    for (int k = m.ve_offset[v]; k < m.ve_offset[v + 1]; ++k) {
      const int code = m.ve_edge[k], e = code >> 1;
      CHECK(((code & 1) ? m.edge_v1[e] : m.edge_v0[e]) == v);
      CHECK(m.other_end(code) != v);
    }
  }
}

TEST_CASE("colouring never gives one colour to both ends of an edge") {
  const auto m = tetrahedron();
  CHECK(m.num_colors() == 4);  // K4 needs four
  std::vector<int> color(m.num_vertices(), -1);
  for (int c = 0; c < m.num_colors(); ++c)
    for (int k = m.color_offset[c]; k < m.color_offset[c + 1]; ++k) color[m.color_vertex[k]] = c;
  for (int e = 0; e < m.num_edges(); ++e) CHECK(color[m.edge_v0[e]] != color[m.edge_v1[e]]);
}

TEST_CASE("volume and stretch of a known shape") {
  auto m = tetrahedron();
  CHECK(m.volume() == doctest::Approx(1.0 / 6.0));
  CHECK(m.max_stretch() == doctest::Approx(0.0));
  m.rest[0] *= 0.5f;  // that edge is now twice its rest length
  CHECK(m.max_stretch() == doctest::Approx(1.0));
}

TEST_CASE("bad triangles are refused") {
  plushie::SimMesh m;
  m.x = m.y = m.z = {0, 1, 2};
  m.tri = {{0, 1, 1}};
  CHECK_THROWS(m.build_topology());
  m.tri = {{0, 1, 5}};
  CHECK_THROWS(m.build_topology());
}

TEST_CASE("Taubin smoothing flattens a bump, holds pinned vertices and does not depend on the thread count" * doctest::test_suite("concurrent")) {
  // A 21 x 21 grid in the plane with its middle vertex lifted by 1.
  const int n = 21;
  plushie::SimMesh grid;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      grid.x.push_back(float(i));
      grid.y.push_back(float(j));
      grid.z.push_back(i == n / 2 && j == n / 2 ? 1.f : 0.f);
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int v = j * n + i;
      grid.tri.push_back({v, v + 1, v + n + 1});
      grid.tri.push_back({v, v + n + 1, v + n});
    }
  grid.build_topology();
  const int corner = 0;
  grid.pinned[corner] = 1;
  grid.x[corner] = -0.5f;  // a pinned vertex off its place stays there
  auto smoothed = [&](int threads) {
    plushie::SimMesh m = grid;
    tbb::task_arena arena(threads);
    arena.execute([&] { plushie::smooth_facets(m, 5); });
    return m;
  };
  const plushie::SimMesh one = smoothed(1), two = smoothed(2);
  const int mid = (n / 2) * n + n / 2;
  CHECK(one.z[mid] < 0.5f);
  CHECK(one.z[mid] > 0.0f);
  CHECK(one.z[mid + 1] > 0.0f);  // spread to its neighbours
  CHECK(std::abs(one.x[mid] - float(n / 2)) < 1e-5f);  // the grid's symmetry holds the middle in place
  CHECK(one.x[corner] == -0.5f);
  CHECK(one.y[corner] == 0.0f);
  CHECK(one.x == two.x);
  CHECK(one.y == two.y);
  CHECK(one.z == two.z);
}
