// engine/query/surface_query: where a view-plane point meets the model, against hits worked out by hand
// on a square pillow whose front is lifted to z = +1 and back pushed to z = -1 (the rim stays at 0).
#include <doctest/doctest.h>

#include <cmath>

#include "engine/query/surface_query.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

namespace {

// A 4 x 4 cm square pillow about the origin, its front's inner vertices at z = +1, the back's at -1.
Model lifted_square() {
  Model m = flat_pillow({{-2, -2}, {2, -2}, {2, 2}, {-2, 2}}, 1.0);
  const Patch& front = m.pattern.patch(0);
  const Patch& back = m.pattern.patch(1);
  const auto fb = front.boundary_flags(), bb = back.boundary_flags();
  for (int32_t i = 0; i < front.num_vertices(); ++i) {
    if (fb[i]) continue;
    Eigen::Vector3d w = m.world(front.vertex3d(i));
    m.set_world(front.vertex3d(i), {w.x(), w.y(), 1.0});
  }
  for (int32_t i = 0; i < back.num_vertices(); ++i) {
    if (bb[i]) continue;
    Eigen::Vector3d w = m.world(back.vertex3d(i));
    m.set_world(back.vertex3d(i), {w.x(), w.y(), -1.0});
  }
  return m;
}

}  // namespace

TEST_CASE("the surface query finds the front-most triangle under a point, with its patch and (u, v)") {
  const Model m = lifted_square();
  const Patch& front = m.pattern.patch(0);
  const SurfaceQuery seen(m, View{});
  // An inner front vertex: hit there, on the front patch, at its own (u, v), at depth +1.
  const auto fb = front.boundary_flags();
  int32_t inner = 0;
  while (fb[inner]) ++inner;
  const Eigen::Vector3d at = m.world(front.vertex3d(inner));
  const SurfaceHit h = seen.at(at.head<2>());
  REQUIRE(h.hit);
  CHECK(h.patch == 0);
  CHECK(h.depth == doctest::Approx(1.0));
  CHECK((h.uv - front.uv(inner)).norm() < 1e-9);
  CHECK((h.world - at).norm() < 1e-6);
  CHECK(h.weights.sum() == doctest::Approx(1.0));
  CHECK(h.weights.maxCoeff() == doctest::Approx(1.0));
  // Any point inside: the hit lies on the surface right under it, and its (u, v) maps back onto it
  // through the same triangle of the pattern.
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0.3, -0.7), Eigen::Vector2d(-1.1, 1.4), Eigen::Vector2d(1.9, 0.0)}) {
    CAPTURE(p.transpose());
    const SurfaceHit q = seen.at(p);
    REQUIRE(q.hit);
    CHECK(q.patch == 0);
    CHECK((q.world.head<2>() - p).norm() < 1e-6);
    CHECK(q.depth >= 0.0);
    CHECK(q.depth <= 1.0 + 1e-9);
    const auto tris = front.triangles();
    const auto& t = tris[q.patch_triangle];
    CHECK(q.face == q.patch_triangle);  // the front's triangles are the first faces
    const Eigen::Vector2d uv = q.weights[0] * front.uv(t[0]) + q.weights[1] * front.uv(t[1]) + q.weights[2] * front.uv(t[2]);
    CHECK((q.uv - uv).norm() < 1e-12);
  }
  // From behind (yaw 180), the back is in front: the same world point is hit on the back patch.
  View behind;
  behind.yaw_deg = 180.0;
  const SurfaceQuery back_seen(m, behind);
  const Eigen::Vector3d in_view = behind.to_view({0.3, -0.7, 0.0});
  const SurfaceHit b = back_seen.at(in_view.head<2>());
  REQUIRE(b.hit);
  CHECK(b.patch == 1);
  CHECK(b.world.z() < 0.0);
  // Off the model, or not a number: no hit.
  CHECK_FALSE(seen.at({2.5, 0.0}).hit);
  CHECK_FALSE(seen.at({0.0, -9.0}).hit);
  CHECK_FALSE(seen.at({NAN, 0.0}).hit);
  const auto along = seen.along({{-3, 0}, {0, 0}, {3, 0}});
  REQUIRE(along.size() == 3);
  CHECK_FALSE(along[0].hit);
  CHECK(along[1].hit);
  CHECK_FALSE(along[2].hit);
}

TEST_CASE("the surface query on an empty model hits nothing") {
  const Model empty;
  CHECK_FALSE(SurfaceQuery(empty, View{}).at({0, 0}).hit);
}
