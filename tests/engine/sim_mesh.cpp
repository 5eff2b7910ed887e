#include "engine/core/sim_mesh.hpp"

#include <doctest/doctest.h>

#include <set>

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
