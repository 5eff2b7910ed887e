// Model::validity_problem() on small hand-built models: each invariant, broken on purpose, is named.
#include <doctest/doctest.h>

#include <array>
#include <limits>
#include <string>

#include "engine/core/model.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

namespace {

// Adds two triangles sewn into a closed "pillow": front (0,0) (1,0) (0,1) and its mirror image (or, with
// mirrored false, a copy: the same side out twice), all three vertices on the rim, sewn by two seams (0-1
// and 1-2-0); 3D vertices v3[0..2], patch ids from next_patch_id.
void add_two_triangles(Pattern& p, std::array<int32_t, 3> v3, bool mirrored = true) {
  const std::vector<Eigen::Vector2d> uv = {{0, 0}, {1, 0}, {0, 1}}, back = {{0, 0}, {-1, 0}, {0, 1}};
  const int32_t front_id = p.next_patch_id++, back_id = p.next_patch_id++;
  const std::vector<int32_t> ids(v3.begin(), v3.end());
  p.patches.push_back(Patch::from_triangles(front_id, "front", uv, {{0, 1, 2}}, ids));
  if (mirrored) p.patches.push_back(Patch::from_triangles(back_id, "back", back, {{0, 2, 1}}, ids));
  else p.patches.push_back(Patch::from_triangles(back_id, "back", uv, {{0, 1, 2}}, ids));
  p.seams.push_back(Seam{p.next_seam_id++, SeamKind::Seam, {SeamSide{front_id, {0, 1}}, SeamSide{back_id, {0, 1}}}});
  p.seams.push_back(Seam{p.next_seam_id++, SeamKind::Seam, {SeamSide{front_id, {1, 2, 0}}, SeamSide{back_id, {1, 2, 0}}}});
}

// 3 vertices, 2 faces, 3 edges with two faces each.
Model two_triangles(bool mirrored = true) {
  Model m;
  add_two_triangles(m.pattern, {0, 1, 2}, mirrored);
  m.mesh.x = {0, 1, 0};
  m.mesh.y = {0, 0, 1};
  m.mesh.z = {0, 0, 0};
  m.compile();
  return m;
}

bool says(const std::string& problem, const char* what) {
  CAPTURE(problem);
  return problem.find(what) != std::string::npos;
}

}  // namespace

TEST_CASE("a hand-built two-triangle pillow keeps every invariant, and each one broken is named") {
  const Model good = two_triangles();
  REQUIRE(good.validity_problem() == "");
  CHECK(good.mesh.num_edges() == 3);
  CHECK(Model{}.validity_problem() == "");  // an empty canvas

  auto broken = [&](auto&& edit) {
    Model m = good;
    edit(m);
    return m.validity_problem();
  };
  CHECK(says(broken([](Model& m) { m.pattern.patches[1].id = 0; }), "two patches have this id"));
  CHECK(says(broken([](Model& m) { m.pattern.next_patch_id = 1; }), "outside [0, next_patch_id"));
  CHECK(says(broken([](Model& m) { m.pattern.seams[1].id = 1; }), "two seams have this id"));
  CHECK(says(broken([](Model& m) { m.pattern.seams[0].kind = SeamKind::Dart; }), "a dart whose sides lie on two patches"));
  CHECK(says(broken([](Model& m) { m.pattern.seams[0].sides[1].patch = 0; }), "both sides lie on one patch but it is not a dart"));
  CHECK(says(broken([](Model& m) { m.pattern.seams[0].sides[1].vertices.push_back(2); }), "its sides have 2 and 3 vertices"));
  CHECK(says(broken([](Model& m) { m.pattern.seams[0].sides[0].vertices = {0}; m.pattern.seams[0].sides[1].vertices = {0}; }),
             "fewer than two vertices"));
  CHECK(says(broken([](Model& m) { m.pattern.seams[0].sides[1].patch = 7; }), "which does not exist"));
  CHECK(says(broken([](Model& m) { m.pattern.seams[0].sides[0].vertices[1] = 9; }), "names vertex 9"));
  // Sewing the front's 0-1 to the back's 1-0 reverses the seam: its points are not one 3D vertex.
  CHECK(says(broken([](Model& m) { m.pattern.seams[0].sides[1].vertices = {1, 0}; }), "is not one 3D vertex"));
  CHECK(says(broken([](Model& m) { m.pattern.seams.pop_back(); }), "is sewn to nothing"));
  CHECK(says(broken([](Model& m) {
               m.pattern.seams[1].sides[0].vertices = {1, 2, 0, 1};
               m.pattern.seams[1].sides[1].vertices = {1, 2, 0, 1};
             }),
             "is sewn twice"));
  CHECK(says(broken([](Model& m) { m.pattern.patches[1].set_vertex3d(2, 5); }), "has no pattern vertex: 3D ids are not contiguous"));
  CHECK(says(broken([](Model& m) { m.mesh.x.push_back(0); m.mesh.y.push_back(0); m.mesh.z.push_back(0); }), "4 vertices for the pattern's 3"));
  CHECK(says(broken([](Model& m) { m.mesh.z[1] = std::numeric_limits<float>::quiet_NaN(); }), "not finite"));
  CHECK(says(broken([](Model& m) { m.mesh.tri[1] = {0, 1, 2}; }), "is not patch 1 (back)'s triangle"));
  CHECK(says(broken([](Model& m) { m.mesh.tri.pop_back(); }), "fewer triangles than the pattern"));
  CHECK(says(broken([](Model& m) { m.mesh.rest[2] = 0.0f; }), "has rest length 0"));
  CHECK(says(broken([](Model& m) { m.mesh.rest[1] *= 1.01f; }), "rest lengths not updated"));
  CHECK(says(broken([](Model& m) { m.mesh.edge_f1[0] = -1; }), "has one face: the surface is open there"));
  CHECK(says(broken([](Model& m) { m.pattern.patches[0].set_uv(2, {2, -1}); }), "flipped or degenerate"));
  // The same side out twice: each patch is valid, the seams sew, but the surface is not oriented.
  CHECK(says(two_triangles(false).validity_problem(), "run the same way along it"));
}

TEST_CASE("two pillows that share a 3D vertex no seam joins are caught") {
  Model m;
  add_two_triangles(m.pattern, {0, 1, 2});
  add_two_triangles(m.pattern, {0, 4, 3});  // the second pillow's first corner glued onto the first's
  m.mesh.x = {0, 1, 0, 5, 6};
  m.mesh.y = {0, 0, 1, 1, 0};
  m.mesh.z = {0, 0, 0, 0, 0};
  m.compile();
  CHECK(says(m.validity_problem(), "joins pattern vertices that no seam sews together"));
  Model apart;
  add_two_triangles(apart.pattern, {0, 1, 2});
  add_two_triangles(apart.pattern, {3, 4, 5});
  apart.mesh.x = {0, 1, 0, 5, 6, 5};
  apart.mesh.y = {0, 0, 1, 0, 0, 1};
  apart.mesh.z = {0, 0, 0, 0, 0, 0};
  apart.compile();
  CHECK(apart.validity_problem() == "");  // two closed pieces (a part held by pins is one) are valid
}

TEST_CASE("the flat pillow and its remesh-free edits keep the invariants at several resolutions") {
  for (double edge : {1.0, 0.5, 0.25}) {
    CAPTURE(edge);
    Model m = test::pillow(4.0, edge);
    CHECK(m.validity_problem() == "");
    // An interior vertex of the front given another patch's 3D vertex: it is no longer its vertex's only source.
    const auto flags = m.pattern.patches[0].boundary_flags();
    int32_t inner = 0;
    while (flags[inner]) ++inner;
    const int32_t was = m.pattern.patches[0].vertex3d(inner);
    m.pattern.patches[0].set_vertex3d(inner, m.pattern.patches[1].vertex3d(0));
    CHECK(says(m.validity_problem(), "one of them inside its patch"));
    m.pattern.patches[0].set_vertex3d(inner, was);
    CHECK(m.validity_problem() == "");
  }
}
