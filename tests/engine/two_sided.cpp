// engine/surgery/two_sided: a planar mesh becomes a front and a mirrored back sewn at the rim.
#include <doctest/doctest.h>

#include <stdexcept>

#include "engine/geom/mesher.hpp"
#include "engine/surgery/two_sided.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

TEST_CASE("a flat pillow: two patches, the rim shared in 3D, two seams split at the top and the bottom") {
  for (double edge : {1.0, 0.4}) {
    CAPTURE(edge);
    const Polyline2 outline = test::circle(3.0, 64, {10.0, -5.0});
    const Model m = flat_pillow(outline, edge);
    REQUIRE(m.validity_problem() == "");
    REQUIRE(m.pattern.patches.size() == 2);
    const Patch& front = m.pattern.patch(0);
    const Patch& back = m.pattern.patch(1);
    CHECK(m.pattern.next_patch_id == 2);
    CHECK(m.pattern.next_seam_id == 3);
    // The back is the front's mirror image: the same triangles reversed, u negated.
    CHECK(back.num_vertices() == front.num_vertices());
    CHECK(back.uv(5).x() == -front.uv(5).x());
    CHECK(back.uv(5).y() == front.uv(5).y());
    // Rim vertices are one 3D vertex for both; interior ones are the back's own.
    const auto rim = front.boundary_loops()[0];
    const auto on_rim = front.boundary_flags();
    int interior = 0;
    for (int32_t i = 0; i < front.num_vertices(); ++i) {
      if (on_rim[i]) CHECK(back.vertex3d(i) == front.vertex3d(i));
      else interior += back.vertex3d(i) != front.vertex3d(i);
    }
    CHECK(m.mesh.num_vertices() == front.num_vertices() + interior);
    // Two seams, each an open run from the rim's highest point to its lowest (or back), covering the rim.
    REQUIRE(m.pattern.seams.size() == 2);
    size_t covered = 0;
    double top = -1e30, bottom = 1e30;
    for (int32_t v : rim) {
      top = std::max(top, front.uv(v).y());
      bottom = std::min(bottom, front.uv(v).y());
    }
    for (const Seam& s : m.pattern.seams) {
      covered += s.sides[0].vertices.size() - 1;
      const double y0 = front.uv(s.sides[0].vertices.front()).y(), y1 = front.uv(s.sides[0].vertices.back()).y();
      CHECK(std::max(y0, y1) == top);
      CHECK(std::min(y0, y1) == bottom);
    }
    CHECK(covered == rim.size());
    // Flat in the view plane through the world origin (z = 0 for the front view), its own origin at the
    // outline's centre.
    CHECK(m.origin.x() == doctest::Approx(10.0));
    CHECK(m.origin.y() == doctest::Approx(-5.0));
    for (int32_t v = 0; v < m.mesh.num_vertices(); ++v) CHECK(m.world(v).z() == 0.0);
  }
}

TEST_CASE("a planar mesh whose region falls apart is refused, and the pillow is the whole model") {
  // Two squares apart: one mesh, two outlines.
  PlanarMesh two;
  two.vertices = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {3, 0}, {4, 0}, {4, 1}, {3, 1}};
  two.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  CHECK_THROWS_WITH_AS(make_two_sided(two, 0, 1), doctest::Contains("falls apart"), std::exception);
  Model m = flat_pillow(test::circle(2.0, 40), 0.8);
  Patch extra = m.pattern.patches[0];
  extra.id = 7;
  m.pattern.patches.push_back(std::move(extra));
  const PlanarMesh disc = mesh_polygon(test::circle(2.0, 24), 0.8);
  CHECK_THROWS_AS(install_two_sided(m, make_two_sided(disc, 0, 1), disc.vertices, {}, {1, 2}), std::logic_error);
}
