// engine/surgery/sew_patch: boundary edges split with their seams kept paired, and a patch sewn into a
// hole, on small hand-built patterns with exact expectations.
#include <doctest/doctest.h>

#include <algorithm>
#include <stdexcept>

#include "engine/surgery/sew_patch.hpp"
#include "engine/surgery/two_sided.hpp"

using namespace plushie;

namespace {

// Every seam sews the same 3D vertices on both sides, with sides of equal length.
void check_seams_paired(const Pattern& p) {
  for (const Seam& seam : p.seams) {
    CAPTURE(seam.id);
    REQUIRE(seam.sides[0].vertices.size() == seam.sides[1].vertices.size());
    const Patch& a = p.patch(seam.sides[0].patch);
    const Patch& b = p.patch(seam.sides[1].patch);
    for (size_t i = 0; i < seam.sides[0].vertices.size(); ++i)
      CHECK(a.vertex3d(seam.sides[0].vertices[i]) == b.vertex3d(seam.sides[1].vertices[i]));
  }
  CHECK(p.max_seam_mismatch() < 1e-12);
}

// A 3 x 3 cm square pillow whose front has a 1 x 1 cm square hole in its middle: front vertex j * 4 + i at
// (i, j) (3D vertex the same), the back the full grid mirrored (u -> -u), its four inner vertices 3D 16-19;
// the rim sewn by two seams. Everything is sewn but the hole, whose edges run clockwise about it.
Pattern holed_pillow() {
  std::vector<Eigen::Vector2d> uv;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) uv.emplace_back(i, j);
  auto at = [](int i, int j) { return j * 4 + i; };
  std::vector<std::array<int32_t, 3>> front_tris, back_tris;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const int32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if (!(i == 1 && j == 1)) {
        front_tris.push_back({a, b, c});
        front_tris.push_back({a, c, d});
      }
      back_tris.push_back({a, c, b});  // mirrored: reversed so it reads counter-clockwise from outside
      back_tris.push_back({a, d, c});
    }
  std::vector<int32_t> front_v3(16), back_v3(16);
  std::vector<Eigen::Vector2d> back_uv(16);
  int32_t inner = 16;
  for (int32_t v = 0; v < 16; ++v) {
    front_v3[v] = v;
    const int i = v % 4, j = v / 4;
    back_v3[v] = (i == 0 || i == 3 || j == 0 || j == 3) ? v : inner++;
    back_uv[v] = mirrored(uv[v]);
  }
  Pattern p;
  p.patches.push_back(Patch::from_triangles(0, "front", uv, front_tris, front_v3));
  p.patches.push_back(Patch::from_triangles(1, "back", back_uv, back_tris, back_v3));
  const std::vector<int32_t> ring{at(0, 0), at(1, 0), at(2, 0), at(3, 0), at(3, 1), at(3, 2),
                                  at(3, 3), at(2, 3), at(1, 3), at(0, 3), at(0, 2), at(0, 1)};
  for (int s = 0; s < 2; ++s) {
    Seam seam;
    seam.id = s + 1;
    seam.sides[0].patch = 0;
    seam.sides[1].patch = 1;
    for (int k = 6 * s; k <= 6 * s + 6; ++k) {
      seam.sides[0].vertices.push_back(ring[k % 12]);
      seam.sides[1].vertices.push_back(ring[k % 12]);
    }
    p.seams.push_back(seam);
  }
  p.next_patch_id = 2;
  p.next_seam_id = 3;
  return p;
}

}  // namespace

TEST_CASE("the boundary edge index finds each boundary edge by its 3D ends, directed, and knows which are sewn") {
  const Pattern p = holed_pillow();
  const BoundaryEdges edges(p);
  // The hole's edge from (2, 1) to (1, 1): the front's triangle (1,0)-(2,1)-(1,1) runs it so.
  const auto* hole = edges.find(6, 5);
  REQUIRE(hole);
  CHECK(hole->patch == 0);
  CHECK(hole->from == 6);
  CHECK(hole->to == 5);
  CHECK_FALSE(hole->sewn);
  CHECK(edges.find(5, 6) == nullptr);
  const auto* rim = edges.find(0, 1);
  REQUIRE(rim);
  CHECK(rim->sewn);
  const auto* back_rim = edges.find(1, 0);
  REQUIRE(back_rim);
  CHECK(back_rim->patch == 1);
  CHECK(edges.find(0, 5) == nullptr);  // inside
}

TEST_CASE("splitting a sewn edge splits both sides of its seam at the same points, the rest bit for bit") {
  const Model m = flat_pillow({{-2, -2}, {2, -2}, {2, 2}, {-2, 2}}, 0.7);
  const Pattern& old = m.pattern;
  REQUIRE(old.validity_problem().empty());
  const BoundaryEdges edges(old);
  // A rim edge of the front (sewn to the back).
  const auto loops = old.patches[0].boundary_loops();
  const int32_t pa = loops.front()[3], pb = loops.front()[4];
  const int32_t a = old.patches[0].vertex3d(pa), b = old.patches[0].vertex3d(pb);
  REQUIRE(edges.find(a, b));
  REQUIRE(edges.find(a, b)->sewn);
  const int32_t n3 = old.num_vertices3d();
  const SplitEdges split = split_boundary_edges(old, {{a, b, {0.25, 0.6}}});
  const Pattern& p = split.pattern;
  CHECK(p.validity_problem().empty());
  check_seams_paired(p);
  CHECK(p.num_vertices3d() == n3 + 2);
  CHECK(split.edge_a == std::vector<int32_t>{a, a});
  CHECK(split.edge_b == std::vector<int32_t>{b, b});
  CHECK(split.edge_t == std::vector<double>{0.25, 0.6});
  for (size_t pi = 0; pi < 2; ++pi) {
    const Patch& before = old.patches[pi];
    const Patch& after = p.patches[pi];
    CAPTURE(pi);
    CHECK(after.id == before.id);
    REQUIRE(after.num_vertices() == before.num_vertices() + 2);
    CHECK(after.num_triangles() == before.num_triangles() + 2);
    CHECK(after.area() == doctest::Approx(before.area()).epsilon(1e-14));
    for (int32_t v = 0; v < before.num_vertices(); ++v) {
      CHECK(after.uv(v) == before.uv(v));  // bit for bit
      CHECK(after.vertex3d(v) == before.vertex3d(v));
      CHECK(split.patches[pi].vertex_from[v] == v);
    }
    // The new vertices are where the fractions say, on the edge between the 3D ends a and b.
    int32_t ea = -1, eb = -1;
    for (int32_t v = 0; v < before.num_vertices(); ++v) {
      if (before.vertex3d(v) == a) ea = v;
      if (before.vertex3d(v) == b) eb = v;
    }
    REQUIRE(ea >= 0);
    REQUIRE(eb >= 0);
    for (int k = 0; k < 2; ++k) {
      const int32_t v = before.num_vertices() + k;
      CHECK(split.patches[pi].vertex_from[v] == -1);
      const int32_t id = after.vertex3d(v);
      REQUIRE((id == n3 || id == n3 + 1));
      const double t = split.edge_t[id - n3];
      const Eigen::Vector2d expected = (1.0 - t) * before.uv(ea) + t * before.uv(eb);
      CHECK((after.uv(v) - expected).norm() < 1e-14);
    }
    for (int32_t t : split.patches[pi].triangle_from) CHECK((t >= 0 && t < before.num_triangles()));
  }
}

TEST_CASE("split_boundary_edges refuses an edge that is not on the boundary, bad fractions, an edge twice") {
  const Pattern p = holed_pillow();
  CHECK_THROWS_AS(split_boundary_edges(p, {{0, 5, {0.5}}}), std::invalid_argument);
  CHECK_THROWS_AS(split_boundary_edges(p, {{6, 5, {0.0}}}), std::invalid_argument);
  CHECK_THROWS_AS(split_boundary_edges(p, {{6, 5, {0.6, 0.4}}}), std::invalid_argument);
  CHECK_THROWS_AS(split_boundary_edges(p, {{6, 5, {0.5}}, {5, 6, {0.5}}}), std::invalid_argument);
}

TEST_CASE("a patch sewn into a hole, with a point split into the hole's edge first, closes the pattern") {
  Pattern p = holed_pillow();
  CHECK_FALSE(p.validity_problem().empty());  // the hole is open
  // The hole's bottom edge (from (2, 1) to (1, 1)) split at its middle: 3D vertex 20 at (1.5, 1).
  SplitEdges split = split_boundary_edges(p, {{6, 5, {0.5}}});
  REQUIRE(split.pattern.num_vertices3d() == 21);
  const Patch& front = split.pattern.patch(0);
  CHECK(front.uv(16) == Eigen::Vector2d(1.5, 1.0));
  // The lid: the hole's corners and the split point counter-clockwise, a centre point inside.
  const std::vector<Eigen::Vector2d> uv{{1, 1}, {1.5, 1}, {2, 1}, {2, 2}, {1, 2}, {1.5, 1.5}};
  const std::vector<std::array<int32_t, 3>> tris{{0, 1, 5}, {1, 2, 5}, {2, 3, 5}, {3, 4, 5}, {4, 0, 5}};
  Patch lid = Patch::from_triangles(7, "lid", uv, tris, {5, 20, 6, 10, 9, -1});
  const SewnPatch sewn = sew_patch(split.pattern, lid);
  const Pattern& q = sewn.pattern;
  CHECK(q.validity_problem().empty());
  check_seams_paired(q);
  REQUIRE(q.patches.size() == 3);
  CHECK(q.patches.back().id == 7);
  CHECK(q.next_patch_id == 8);
  CHECK(sewn.new_vertices == std::vector<int32_t>{5});
  CHECK(q.patches.back().vertex3d(5) == 21);
  // One run all round the hole, split in two open seams of 3 and 4 points: 5 outline points, 5 edges.
  REQUIRE(sewn.seams.size() == 2);
  CHECK(sewn.seams[0] == 3);
  CHECK(sewn.seams[1] == 4);
  size_t points = 0;
  for (const Seam& s : q.seams)
    if (s.id >= 3) {
      CHECK(s.sides[0].patch == 7);
      CHECK(s.sides[1].patch == 0);
      points += s.sides[0].vertices.size();
    }
  CHECK(points == 5 + 2);
  // What was there is as it was.
  for (size_t pi = 0; pi < 2; ++pi) {
    const Patch& before = split.pattern.patches[pi];
    const Patch& after = q.patches[pi];
    REQUIRE(after.num_vertices() == before.num_vertices());
    for (int32_t v = 0; v < before.num_vertices(); ++v) CHECK(after.uv(v) == before.uv(v));
  }
}

TEST_CASE("a patch with new outline vertices leaves those edges open, and a second patch sews onto them") {
  // The hole closed by two halves meeting along its diagonal from (1, 1) to (2, 2), a new point at its
  // middle: the lower one sewn to the hole's bottom and right, its diagonal left open; the upper one sewn
  // to the lower's diagonal and to the hole's top and left.
  const Pattern p = holed_pillow();
  const SewnPatch low = sew_patch(p, Patch::from_triangles(2, "low", {{1, 1}, {2, 1}, {2, 2}, {1.5, 1.5}},
                                                           {{0, 1, 3}, {1, 2, 3}}, {5, 6, 10, -1}));
  CHECK(low.new_vertices == std::vector<int32_t>{3});
  REQUIRE(low.seams.size() == 1);  // the hole's bottom and right, one run
  CHECK(low.pattern.seams.back().sides[0].vertices == std::vector<int32_t>{0, 1, 2});
  CHECK_FALSE(low.pattern.validity_problem().empty());  // the diagonal and the hole's other half are open
  const SewnPatch up = sew_patch(low.pattern, Patch::from_triangles(3, "up", {{1, 1}, {1.5, 1.5}, {2, 2}, {1, 2}},
                                                                   {{0, 1, 3}, {1, 2, 3}}, {5, 20, 10, 9}));
  CHECK(up.new_vertices.empty());
  CHECK(up.seams.size() == 2);  // with the lower half along the diagonal, with the front round the top and left
  CHECK(up.pattern.validity_problem().empty());
  check_seams_paired(up.pattern);
}

TEST_CASE("sew_patch refuses a patch that does not fit the pattern's open edges") {
  const Pattern p = holed_pillow();
  const std::vector<Eigen::Vector2d> uv{{1, 1}, {2, 1}, {2, 2}, {1, 2}, {1.5, 1.5}};
  const std::vector<std::array<int32_t, 3>> tris{{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  CHECK_NOTHROW(sew_patch(p, Patch::from_triangles(2, "lid", uv, tris, {5, 6, 10, 9, -1})));
  // Turned the wrong way round: each outline edge meets its hole edge running the same way.
  CHECK_THROWS_AS(sew_patch(p, Patch::from_triangles(2, "lid", uv, tris, {5, 9, 10, 6, -1})), std::invalid_argument);
  // Sewn onto the rim, which is sewn already.
  CHECK_THROWS_AS(sew_patch(p, Patch::from_triangles(2, "lid", uv, tris, {1, 0, 4, 5, -1})), std::invalid_argument);
  // An inner vertex given a 3D vertex; an outline vertex given one the pattern has not; a patch id in use.
  CHECK_THROWS_AS(sew_patch(p, Patch::from_triangles(2, "lid", uv, tris, {5, 6, 10, 9, 0})), std::invalid_argument);
  CHECK_THROWS_AS(sew_patch(p, Patch::from_triangles(2, "lid", uv, tris, {5, 6, 10, 9, 25})), std::invalid_argument);
  CHECK_THROWS_AS(sew_patch(p, Patch::from_triangles(1, "lid", uv, tris, {5, 6, 10, 9, -1})), std::invalid_argument);
}
