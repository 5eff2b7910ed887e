// engine/query/sweep_cut: the loops where a stroke swept along the view cuts a stuffed pillow, against
// what a straight cut and a cut dipping in twice must give.
#include <doctest/doctest.h>

#include <cmath>

#include "engine/query/sweep_cut.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

namespace {

Model stuffed_pillow(double radius, double edge) {
  Model m = test::stuffed_pillow(radius, edge);
  REQUIRE(m.mesh.num_vertices() > 0);
  return m;
}

}  // namespace

TEST_CASE("a straight stroke across a pillow cuts it in one closed loop through both patches") {
  const Model m = stuffed_pillow(4.0, 0.4);
  // Drawn upwards at x = 1: its left (kept) is x < 1.
  const Polyline2 stroke{{1.0, -9.0}, {1.0, 0.0}, {1.0, 9.0}};
  const double gap = 0.02;
  const std::vector<double> sides = sweep_sides(m, View{}, stroke, gap);
  for (int32_t v = 0; v < m.mesh.num_vertices(); ++v) {
    CHECK(std::abs(sides[v]) >= gap);
    CHECK((sides[v] > 0) == (m.world(v).x() < 1.0));
  }
  const auto loops = sweep_loops(m, View{}, stroke, sides);
  REQUIRE(loops.size() == 1);
  const SweepLoop& loop = loops.front();
  CHECK(loop.closed);
  CHECK(loop.faces.size() == loop.crossings.size());
  int seam_crossings = 0;
  for (const SweepCrossing& c : loop.crossings) {
    // A straight stroke's distance is linear in x: the crossing lies on the plane x = 1 (up to the
    // vertices pushed off it, at most gap away).
    CHECK(std::abs(c.world.x() - 1.0) <= gap + 1e-9);
    CHECK(c.t > 0.0);
    CHECK(c.t < 1.0);
    CHECK(c.along == doctest::Approx(9.0 + c.world.y()).epsilon(1e-6));
    seam_crossings += m.mesh.seam[c.edge];
  }
  // The loop goes round the pillow: over the front, across the rim seam, back over the back, across again.
  CHECK(seam_crossings == 2);
  double zmin = INFINITY, zmax = -INFINITY;
  for (const SweepCrossing& c : loop.crossings) {
    zmin = std::min(zmin, c.world.z());
    zmax = std::max(zmax, c.world.z());
  }
  CHECK(zmin < -1.0);
  CHECK(zmax > 1.0);
  // Consecutive crossings share their face.
  for (size_t i = 0; i < loop.crossings.size(); ++i) {
    const auto& t = m.mesh.tri[loop.faces[i]];
    auto in_face = [&](int32_t e) {
      int n = 0;
      for (int32_t v : t) n += v == m.mesh.edge_v0[e] || v == m.mesh.edge_v1[e];
      return n == 2;
    };
    CHECK(in_face(loop.crossings[i].edge));
    CHECK(in_face(loop.crossings[(i + 1) % loop.crossings.size()].edge));
  }
}

TEST_CASE("a stroke that dips into the model twice cuts it in two loops, one that misses it, in none") {
  const Model m = stuffed_pillow(4.0, 0.4);
  // Left to right, dipping down into the pillow's top twice (the kept side is above the stroke).
  const Polyline2 w{{-8.0, 6.0}, {-1.5, 1.2}, {0.0, 8.0}, {1.5, 1.2}, {8.0, 6.0}};
  const auto loops = sweep_loops(m, View{}, w, sweep_sides(m, View{}, w, 0.02));
  REQUIRE(loops.size() == 2);
  CHECK(loops[0].closed);
  CHECK(loops[1].closed);
  const Polyline2 away{{-8.0, 9.0}, {8.0, 9.0}};
  CHECK(sweep_loops(m, View{}, away, sweep_sides(m, View{}, away, 0.02)).empty());
}
