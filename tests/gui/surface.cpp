// The display surface (OpenSubdiv): the index rules the window relies on to draw seams on the smooth
// surface, colour each patch, and texture it.
#include <doctest/doctest.h>

#include "engine/sim/paper_cycle.hpp"
#include "frontends/glfw/subdivision.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

namespace {

Model inflated_pillow() {
  Model m = test::pillow(3.0, 0.5);
  PaperCycleSolver s;
  s.reset(m.mesh);
  s.run(m.mesh, 300);
  return m;
}

Eigen::Vector3d at(const std::vector<float>& xyz, uint32_t i) { return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}; }
Eigen::Vector3d vertex(const Model& m, int32_t v) { return {m.mesh.x[v], m.mesh.y[v], m.mesh.z[v]}; }

gui::SurfaceUV pattern_uv(const Model& m) {
  gui::SurfaceUV uv;
  int base = 0;
  for (const Patch& p : m.pattern.patches) {
    const auto all = p.all_uv();
    for (const auto& q : all) uv.values.insert(uv.values.end(), {float(q.x()), float(q.y())});
    for (const auto& t : p.triangles()) uv.corners.insert(uv.corners.end(), {base + t[0], base + t[1], base + t[2]});
    base += int(all.size());
  }
  return uv;
}

}  // namespace

TEST_CASE("refined vertices keep their index, edge children follow, and faces keep their parent's order") {
  const Model m = inflated_pillow();
  const double h = m.mesh.mean_rest_length();
  gui::DisplaySurface s;
  s.update(m.mesh, Eigen::Vector3d::Zero(), 1);
  REQUIRE(s.level() == 1);
  CHECK(s.vertex_positions().size() / 3 == size_t(m.mesh.num_vertices() + m.mesh.num_edges()));
  CHECK(s.triangles().size() / 3 == 4 * size_t(m.mesh.num_faces()));
  // Without texture coordinates the drawn vertices are the refined ones.
  CHECK(s.positions() == s.vertex_positions());
  // Every mesh edge (a, b) refines to [a, child of the edge, b], the child near the edge's middle, and
  // the children of a and b near a and b.
  for (int32_t e = 0; e < m.mesh.num_edges(); e += 7) {
    const int32_t a = m.mesh.edge_v0[e], b = m.mesh.edge_v1[e];
    const auto chain = s.refine_chain({a, b});
    REQUIRE(chain.size() == 3);
    CHECK(chain[0] == uint32_t(a));
    CHECK(chain[2] == uint32_t(b));
    CHECK((at(s.vertex_positions(), chain[1]) - 0.5 * (vertex(m, a) + vertex(m, b))).norm() < 0.35 * h);
    CHECK((at(s.vertex_positions(), chain[0]) - vertex(m, a)).norm() < 0.5 * h);
  }
  s.update(m.mesh, Eigen::Vector3d::Zero(), 2);
  REQUIRE(s.level() == 2);
  CHECK(s.refine_chain({m.mesh.edge_v0[0], m.mesh.edge_v1[0]}).size() == 5);
  // Refined face i lies on original face i >> 4 (level 2): its centroid is close to that face.
  for (size_t f = 0; f < s.triangles().size() / 3; f += 13) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) c += at(s.positions(), s.triangles()[3 * f + k]) / 3.0;
    const auto& t = m.mesh.tri[f >> 4];
    const Eigen::Vector3d parent = (vertex(m, t[0]) + vertex(m, t[1]) + vertex(m, t[2])) / 3.0;
    // A corner's sub-face lies towards that corner: within the parent's reach from its centroid (a
    // long thin parent reaches further than a mean edge), plus what the smoothing moves.
    double reach = 0.0;
    for (int k = 0; k < 3; ++k) reach = std::max(reach, (vertex(m, t[k]) - parent).norm());
    CHECK((c - parent).norm() < 0.6 * reach + 0.2 * h);
  }
  // The level is capped by the triangle budget.
  s.update(m.mesh, Eigen::Vector3d::Zero(), 3, nullptr, 16 * int64_t(m.mesh.num_faces()));
  CHECK(s.level() == 2);
}

TEST_CASE("texture coordinates are face-varying: seam vertices are drawn once per patch") {
  const Model m = inflated_pillow();
  const gui::SurfaceUV uv = pattern_uv(m);
  gui::DisplaySurface s;
  s.update(m.mesh, Eigen::Vector3d(1, 2, 3), 2, &uv);
  REQUIRE(s.level() == 2);
  const size_t drawn = s.positions().size() / 3, refined = s.vertex_positions().size() / 3;
  CHECK(s.uvs().size() == 2 * drawn);
  CHECK(s.normals().size() == 3 * drawn);
  CHECK(drawn > refined);  // the rim's vertices appear in both patches
  // Each patch's refined faces (a contiguous range, patches in order) take (u, v) inside that patch's box.
  size_t first = 0;
  for (const Patch& p : m.pattern.patches) {
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const auto& q : p.all_uv()) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    const size_t count = 16 * p.triangles().size();
    for (size_t f = first; f < first + count; f += 5)
      for (int k = 0; k < 3; ++k) {
        const uint32_t d = s.triangles()[3 * f + k];
        const Eigen::Vector2d q(s.uvs()[2 * d], s.uvs()[2 * d + 1]);
        CHECK(q.x() >= lo.x() - 1e-4);
        CHECK(q.x() <= hi.x() + 1e-4);
        CHECK(q.y() >= lo.y() - 1e-4);
        CHECK(q.y() <= hi.y() + 1e-4);
      }
    first += count;
  }
  // The origin is added: positions are world cm.
  gui::DisplaySurface plain;
  plain.update(m.mesh, Eigen::Vector3d::Zero(), 2);
  CHECK((at(s.vertex_positions(), 0) - at(plain.vertex_positions(), 0) - Eigen::Vector3d(1, 2, 3)).norm() < 1e-4);
}
