// Model::validity_problem() on small hand-built models: each invariant, broken on purpose, is named.
#include <doctest/doctest.h>

#include <limits>
#include <string>

#include "engine/core/model.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

namespace {

// Two triangles sewn into a closed "pillow": front (0,0) (1,0) (0,1) and its mirror image, all three
// vertices on the rim, sewn by two seams (0-1 and 1-2-0). 3 vertices, 2 faces, 3 edges with two faces each.
Model two_triangles() {
  Model m;
  const std::vector<Eigen::Vector2d> uv = {{0, 0}, {1, 0}, {0, 1}}, back = {{0, 0}, {-1, 0}, {0, 1}};
  m.pattern.patches.push_back(Patch::from_triangles(0, "front", uv, {{0, 1, 2}}, {0, 1, 2}));
  m.pattern.patches.push_back(Patch::from_triangles(1, "back", back, {{0, 2, 1}}, {0, 1, 2}));
  m.pattern.next_patch_id = 2;
  Seam a{1, SeamKind::Seam, {SeamSide{0, {0, 1}}, SeamSide{1, {0, 1}}}};
  Seam b{2, SeamKind::Seam, {SeamSide{0, {1, 2, 0}}, SeamSide{1, {1, 2, 0}}}};
  m.pattern.seams = {a, b};
  m.pattern.next_seam_id = 3;
  m.mesh.x = {0, 1, 0};
  m.mesh.y = {0, 0, 1};
  m.mesh.z = {0, 0, 0};
  m.compile();
  return m;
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
  CHECK(broken([](Model& m) { m.pattern.patches[1].id = 0; }).find("two patches have this id") != std::string::npos);
  CHECK(broken([](Model& m) { m.pattern.next_patch_id = 1; }).find("outside [0, next_patch_id") != std::string::npos);
  CHECK(broken([](Model& m) { m.pattern.seams[1].id = 1; }).find("two seams have this id") != std::string::npos);
  CHECK(broken([](Model& m) { m.pattern.seams[0].kind = SeamKind::Dart; }).find("a dart whose sides lie on two patches") != std::string::npos);
  CHECK(broken([](Model& m) { m.pattern.seams[0].sides[1].vertices.push_back(2); }).find("its sides have 2 and 3 vertices") != std::string::npos);
  CHECK(broken([](Model& m) { m.pattern.seams[0].sides[1].patch = 7; }).find("which does not exist") != std::string::npos);
  CHECK(broken([](Model& m) { m.pattern.seams[0].sides[0].vertices[1] = 9; }).find("names vertex 9") != std::string::npos);
  // Sewing the front's 0-1 to the back's 1-0 reverses the seam: its points are not one 3D vertex.
  CHECK(broken([](Model& m) { m.pattern.seams[0].sides[1].vertices = {1, 0}; }).find("is not one 3D vertex") != std::string::npos);
  CHECK(broken([](Model& m) { m.pattern.seams.pop_back(); }).find("is sewn to nothing") != std::string::npos);
  CHECK(broken([](Model& m) { m.pattern.seams[1].sides[0].vertices = {1, 2, 0, 1}; m.pattern.seams[1].sides[1].vertices = {1, 2, 0, 1}; })
            .find("is sewn twice") != std::string::npos);
  CHECK(broken([](Model& m) { m.pattern.patches[1].set_vertex3d(2, 5); }).find("has no pattern vertex: 3D ids are not contiguous") != std::string::npos);
  CHECK(broken([](Model& m) { m.mesh.x.push_back(0); m.mesh.y.push_back(0); m.mesh.z.push_back(0); }).find("4 vertices for the pattern's 3") != std::string::npos);
  CHECK(broken([](Model& m) { m.mesh.z[1] = std::numeric_limits<float>::quiet_NaN(); }).find("not finite") != std::string::npos);
  CHECK(broken([](Model& m) { m.mesh.tri[1] = {0, 1, 2}; }).find("is not patch 1 (back)'s triangle") != std::string::npos);
  CHECK(broken([](Model& m) { m.mesh.rest[2] = 0.0f; }).find("has rest length 0") != std::string::npos);
  CHECK(broken([](Model& m) { m.pattern.patches[0].set_uv(2, {2, -1}); }).find("flipped or degenerate") != std::string::npos);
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
    CHECK(m.validity_problem() != "");
    m.pattern.patches[0].set_vertex3d(inner, was);
    CHECK(m.validity_problem() == "");
  }
}
