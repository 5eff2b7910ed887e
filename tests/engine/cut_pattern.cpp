// engine/surgery/cut_pattern: a stuffed pillow's pattern cut along a swept stroke, with exact
// expectations: what the cut does not touch keeps its (u, v) and 3D position bit for bit, seams stay
// paired point by point through every split, and the open edges are the cut's loop.
#include <doctest/doctest.h>

#include <cmath>

#include "engine/query/sweep_cut.hpp"
#include "engine/surgery/cross_section.hpp"
#include "engine/surgery/cut_pattern.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

namespace {

Model stuffed_pillow(double radius, double edge) {
  Model m = test::stuffed_pillow(radius, edge);
  REQUIRE(m.mesh.num_vertices() > 0);
  return m;
}

// Every seam of the cut pattern sews the same 3D vertices on both sides, with sides of equal length.
void check_seams_paired(const Pattern& p) {
  for (const Seam& seam : p.seams) {
    CAPTURE(seam.id);
    REQUIRE(seam.sides[0].vertices.size() == seam.sides[1].vertices.size());
    CHECK(seam.sides[0].vertices.size() >= 2);
    const Patch& a = p.patch(seam.sides[0].patch);
    const Patch& b = p.patch(seam.sides[1].patch);
    for (size_t i = 0; i < seam.sides[0].vertices.size(); ++i)
      CHECK(a.vertex3d(seam.sides[0].vertices[i]) == b.vertex3d(seam.sides[1].vertices[i]));
  }
  CHECK(p.max_seam_mismatch() < 1e-9);
}

}  // namespace

TEST_CASE("cutting a pillow's pattern along a straight swept stroke keeps what it does not touch, bit for bit") {
  const Model m = stuffed_pillow(4.0, 0.4);
  const Polyline2 stroke{{1.0, -9.0}, {1.0, 9.0}};  // upwards at x = 1: x > 1 is removed
  const std::vector<double> sides = sweep_sides(m, View{}, stroke, 0.02);
  const PatternCut cut = cut_pattern(m.pattern, sides);
  REQUIRE(cut.pattern.patches.size() == 2);
  CHECK(cut.pattern.patches[0].id == m.pattern.patches[0].id);
  CHECK(cut.pattern.patches[1].id == m.pattern.patches[1].id);
  CHECK(cut.pattern.next_patch_id == m.pattern.next_patch_id);
  for (size_t pi = 0; pi < 2; ++pi) {
    const Patch& now = cut.pattern.patches[pi];
    const Patch& was = m.pattern.patch(cut.patches[pi].old_id);
    CHECK(now.validity_problem() == "");
    CHECK(now.area() < was.area());
    int kept = 0, crossings = 0;
    for (int32_t v = 0; v < now.num_vertices(); ++v) {
      const int32_t from = cut.patches[pi].vertex_from[v];
      if (from >= 0) {
        ++kept;
        CHECK(now.uv(v) == was.uv(from));  // exactly
        CHECK(cut.vertex3d_from[now.vertex3d(v)] == was.vertex3d(from));
      } else {
        ++crossings;
        CHECK(cut.vertex3d_from[now.vertex3d(v)] == -1);
      }
    }
    CHECK(kept > 100);
    CHECK(crossings > 5);
    // Each new triangle lies in the old triangle it came from.
    const auto old_tris = was.triangles();
    const auto tris = now.triangles();
    for (size_t t = 0; t < tris.size(); ++t) {
      const Eigen::Vector2d c = (now.uv(tris[t][0]) + now.uv(tris[t][1]) + now.uv(tris[t][2])) / 3.0;
      const auto& o = old_tris[cut.patches[pi].triangle_from[t]];
      const Polyline2 tri{was.uv(o[0]), was.uv(o[1]), was.uv(o[2])};
      CHECK((point_in_polygon(c, tri) || distance_to_polygon(c, tri) < 1e-9));
    }
  }
  // The rim's right seam is cut twice: its two ends stay, as two seams; the left one is whole.
  CHECK(cut.pattern.seams.size() == m.pattern.seams.size() + 1);
  CHECK(cut.pattern.next_seam_id == m.pattern.next_seam_id + 1);
  check_seams_paired(cut.pattern);
  // The open edges are the cut's loop: as many as its crossings, over the two patches.
  const auto loops = sweep_loops(m, View{}, stroke, sides);
  REQUIRE(loops.size() == 1);
  size_t open = 0;
  for (const auto& e : cut.open_edges) open += e.size();
  CHECK(open == loops.front().crossings.size());
  // Carried onto the new 3D ids: kept vertices exactly where they were, crossings on the plane x = 1.
  const std::vector<Eigen::Vector3d> p = carried_positions(cut, m);
  REQUIRE(p.size() == static_cast<size_t>(cut.pattern.num_vertices3d()));
  for (size_t v = 0; v < p.size(); ++v) {
    if (cut.vertex3d_from[v] >= 0) CHECK(p[v] == m.world(cut.vertex3d_from[v]));
    else CHECK(std::abs(p[v].x() - 1.0) < 0.02 + 1e-9);
  }
}

TEST_CASE("a cut that leaves a patch in two pieces gives the larger the patch's id and the other a new one") {
  const Model m = stuffed_pillow(4.0, 0.4);
  // Dipping into the top twice, deeper on the left: two wedges stay on each side, the left one larger.
  const Polyline2 w{{-8.0, 6.0}, {-1.5, 0.6}, {0.0, 8.0}, {1.5, 1.6}, {8.0, 6.0}};
  const PatternCut cut = cut_pattern(m.pattern, sweep_sides(m, View{}, w, 0.02));
  REQUIRE(cut.pattern.patches.size() == 4);
  CHECK(cut.pattern.next_patch_id == m.pattern.next_patch_id + 2);
  for (size_t pi = 0; pi < 4; ++pi) {
    const Patch& now = cut.pattern.patches[pi];
    CHECK(now.validity_problem() == "");
    if (now.id < m.pattern.next_patch_id) {
      CHECK(now.id == cut.patches[pi].old_id);
      // The piece that keeps the id is the larger of the two cut from that patch.
      for (size_t pj = 0; pj < 4; ++pj)
        if (pj != pi && cut.patches[pj].old_id == now.id) CHECK(cut.pattern.patches[pj].area() < now.area());
    }
  }
  check_seams_paired(cut.pattern);
}

TEST_CASE("cut_pattern refuses sides that do not fit the pattern") {
  const Model m = test::pillow(3.0, 0.8);
  CHECK_THROWS_AS(cut_pattern(m.pattern, std::vector<double>(3, 1.0)), std::invalid_argument);
  std::vector<double> zero(m.pattern.num_vertices3d(), 1.0);
  zero[0] = 0.0;
  CHECK_THROWS_AS(cut_pattern(m.pattern, zero), std::invalid_argument);
}

TEST_CASE("a straight cut's loop unrolls to the cross-section's true shape, and takes the lengths it is sewn to") {
  const Model m = stuffed_pillow(4.0, 0.4);
  const Polyline2 stroke{{1.0, -9.0}, {1.0, 9.0}};
  // Vertices pushed off the plane by at most 1e-7 cm: the crossings lie on it.
  const auto loops = sweep_loops(m, View{}, stroke, sweep_sides(m, View{}, stroke, 1e-7));
  REQUIRE(loops.size() == 1);
  const UnrolledLoop u = unroll_loop(loops.front());
  const size_t n = u.outline.size();
  REQUIRE(n == loops.front().crossings.size());
  CHECK(signed_area(u.outline) > 0);
  CHECK(is_simple_polygon(u.outline));
  // The stroke is straight: the swept surface is the plane x = 1, and the unrolled edges are the 3D ones.
  std::vector<double> lengths;
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d a = loops.front().crossings[u.crossing[k]].world;
    const Eigen::Vector3d b = loops.front().crossings[u.crossing[(k + 1) % n]].world;
    CHECK((u.outline[(k + 1) % n] - u.outline[k]).norm() == doctest::Approx((b - a).norm()).epsilon(1e-5));
    lengths.push_back(1.1 * (b - a).norm() * (k % 2 ? 1.04 : 0.96));  // a pattern's lengths: longer, uneven
  }
  const Polyline2 sized = with_edge_lengths(u.outline, lengths);
  double total = 0.0, want = 0.0;
  for (size_t k = 0; k < n; ++k) {
    total += (sized[(k + 1) % n] - sized[k]).norm();
    want += lengths[k];
  }
  CHECK(total == doctest::Approx(want).epsilon(1e-12));
  // Each edge within 5% of its length (the outline's shape is kept, so its corners shorten the chords
  // a little), and the whole within 1% of the sum, as a seam's sides must be.
  for (size_t k = 0; k < n; ++k) CHECK((sized[(k + 1) % n] - sized[k]).norm() == doctest::Approx(lengths[k]).epsilon(0.05));
  CHECK(is_simple_polygon(sized));
  CHECK_THROWS_AS(with_edge_lengths(u.outline, std::vector<double>(n, -1.0)), std::invalid_argument);
  SweepLoop open = loops.front();
  open.closed = false;
  CHECK_THROWS_AS(unroll_loop(open), std::invalid_argument);
}

TEST_CASE("cut_pattern on a hand-built flat square pillow: crossings exactly where the sides say, areas exact") {
  // A 4 x 4 cm square pillow, flat; the sides u - 0.5 on the front (its (u, v) is the view's (x, y)) and
  // -u - 0.5 on the mirrored back, the same on the shared rim: kept where x > 0.5.
  Model m = flat_pillow({{-2, -2}, {2, -2}, {2, 2}, {-2, 2}}, 0.7);
  std::vector<double> sides(m.pattern.num_vertices3d());
  const Patch& old_front = m.pattern.patches[0];
  const Patch& old_back = m.pattern.patches[1];
  for (int32_t i = 0; i < old_front.num_vertices(); ++i) sides[old_front.vertex3d(i)] = old_front.uv(i).x() - 0.5;
  for (int32_t i = 0; i < old_back.num_vertices(); ++i) sides[old_back.vertex3d(i)] = -old_back.uv(i).x() - 0.5;
  for (double& x : sides)
    if (std::abs(x) < 1e-6) x = 1e-6;
  const PatternCut cut = cut_pattern(m.pattern, sides);
  REQUIRE(cut.pattern.patches.size() == 2);
  // The kept area, worked out apart: each old triangle clipped to x > 0.5 (Sutherland-Hodgman).
  auto kept_area = [](const Patch& p, double sign) {
    double area = 0.0;
    for (const auto& t : p.triangles()) {
      Polyline2 in{p.uv(t[0]), p.uv(t[1]), p.uv(t[2])}, out;
      auto side = [&](const Eigen::Vector2d& q) { return sign * q.x() - 0.5; };
      for (size_t k = 0; k < 3; ++k) {
        const Eigen::Vector2d a = in[k], b = in[(k + 1) % 3];
        if (side(a) > 0) out.push_back(a);
        if ((side(a) > 0) != (side(b) > 0)) out.push_back(a + side(a) / (side(a) - side(b)) * (b - a));
      }
      if (out.size() >= 3) area += signed_area(out);
    }
    return area;
  };
  const Patch& front = cut.pattern.patches[0];
  const Patch& back = cut.pattern.patches[1];
  CHECK(front.area() == doctest::Approx(kept_area(old_front, 1.0)).epsilon(1e-12));
  CHECK(back.area() == doctest::Approx(kept_area(old_back, -1.0)).epsilon(1e-12));
  for (const auto& t : front.triangles()) CHECK(triangle_area(front.uv(t[0]), front.uv(t[1]), front.uv(t[2])) > 0.0);
  int crossings = 0;
  for (int32_t v = 0; v < front.num_vertices(); ++v) {
    if (cut.patches[0].vertex_from[v] >= 0) {
      CHECK(front.uv(v).x() > 0.5);
      continue;
    }
    ++crossings;
    CHECK(std::abs(front.uv(v).x() - 0.5) < 1e-12);
  }
  for (int32_t v = 0; v < back.num_vertices(); ++v)
    if (cut.patches[1].vertex_from[v] < 0) CHECK(std::abs(back.uv(v).x() + 0.5) < 1e-12);
  CHECK(crossings >= 6);
  // The open edges run along x = 0.5 on each side, from one side of the square to the other.
  for (size_t pi = 0; pi < 2; ++pi) {
    const Patch& p = cut.pattern.patches[pi];
    double length = 0.0, lo = INFINITY, hi = -INFINITY;
    for (const auto& [a, b] : cut.open_edges[pi]) {
      length += (p.uv(b) - p.uv(a)).norm();
      lo = std::min({lo, p.uv(a).y(), p.uv(b).y()});
      hi = std::max({hi, p.uv(a).y(), p.uv(b).y()});
    }
    CHECK(length == doctest::Approx(hi - lo).epsilon(1e-12));
    CHECK(hi - lo > 3.5);
  }
  check_seams_paired(cut.pattern);
}
