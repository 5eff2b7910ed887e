#include "engine/core/pattern.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "engine/core/model.hpp"
#include "engine/geom/laplacian.hpp"
#include "engine/geom/mesher.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

TEST_CASE("the mesher covers the region at the requested size") {
  const auto c = test::circle(5.0, 80);
  const PlanarMesh m = mesh_polygon(c, 0.5);
  double area = 0, longest = 0;
  for (const auto& t : m.triangles) {
    const double a = triangle_area(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]);
    CHECK(a > 0);  // counter-clockwise
    area += a;
    for (int k = 0; k < 3; ++k) longest = std::max(longest, (m.vertices[t[k]] - m.vertices[t[(k + 1) % 3]]).norm());
  }
  CHECK(area == doctest::Approx(signed_area(c)).epsilon(1e-9));
  CHECK(longest <= 0.5 * 1.01);
}

namespace {
// A five-pointed star (counter-clockwise), points about `spacing` apart: concave, with narrowing arms.
Polyline2 star_outline(double outer, double inner, double spacing) {
  Polyline2 corners;
  for (int k = 0; k < 10; ++k) {
    const double a = M_PI / 2 + k * M_PI / 5, r = k % 2 ? inner : outer;
    corners.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return resample_closed(corners, spacing);
}

double smallest_angle_deg(const PlanarMesh& m) {
  double least = 180;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d a = m.vertices[t[(k + 1) % 3]] - m.vertices[t[k]], b = m.vertices[t[(k + 2) % 3]] - m.vertices[t[k]];
      least = std::min(least, std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0)) * 180 / M_PI);
    }
  return least;
}
}  // namespace

TEST_CASE("dart throwing fills a region with spaced points clear of its outline, the same on every run") {
  const Polyline2 outline = star_outline(6.0, 2.5, 0.2);
  REQUIRE(signed_area(outline) > 0);
  const double r = 0.1, clearance = 0.15;
  const std::vector<Eigen::Vector2d> seeds = poisson_disk_fill(outline, r, clearance);
  // As many as a packing near Bridson's: a hexagonal packing at spacing r has 2 / (sqrt(3) r^2) per unit
  // area, a maximal random one about 0.7 of that, and the band along the outline holds none.
  const double packing = 2.0 * signed_area(outline) / (std::sqrt(3.0) * r * r);
  CHECK(seeds.size() > 0.4 * packing);
  CHECK(seeds.size() < 0.9 * packing);
  size_t outside = 0, crowded = 0, near_outline = 0;
  for (size_t i = 0; i < seeds.size(); ++i) {
    if (!point_in_polygon(seeds[i], outline)) ++outside;
    for (size_t j = i + 1; j < seeds.size(); ++j)
      if ((seeds[i] - seeds[j]).norm() < r) ++crowded;
    for (const auto& p : outline)
      if ((seeds[i] - p).norm() < clearance) ++near_outline;
  }
  CHECK(outside == 0);
  CHECK(crowded == 0);
  CHECK(near_outline == 0);
  CHECK(poisson_disk_fill(outline, r, clearance) == seeds);
  // No gap left where a disc of 2 r would fit clear of everything: sampled on a fine grid.
  size_t gaps = 0;
  for (double y = -6; y <= 6; y += 0.05)
    for (double x = -6; x <= 6; x += 0.05) {
      const Eigen::Vector2d p(x, y);
      if (!point_in_polygon(p, outline) || distance_to_polygon(p, outline) < clearance + 2 * r) continue;
      bool covered = false;
      for (const auto& q : seeds) covered = covered || (q - p).norm() < 2 * r;
      if (!covered) ++gaps;
    }
  CHECK(gaps == 0);
  // An outline of four far-apart corners (a dart, slanted edges): the seeds stay inside along its long
  // edges too.
  const Polyline2 dart{{0, 0}, {5, 0.5}, {1.5, 1.5}, {0.5, 5}};
  const std::vector<Eigen::Vector2d> in_dart = poisson_disk_fill(dart, r, clearance);
  CHECK(in_dart.size() > 0.4 * 2.0 * signed_area(dart) / (std::sqrt(3.0) * r * r));
  CHECK(std::all_of(in_dart.begin(), in_dart.end(), [&](const auto& p) { return point_in_polygon(p, dart); }));
  // A grid too large for its budget, or arguments that make no sense: nothing.
  CHECK(poisson_disk_fill(outline, r, clearance, 1000).empty());
  CHECK(poisson_disk_fill(outline, r, 0.5 * r).empty());
  CHECK(poisson_disk_fill(outline, 0.0, clearance).empty());
  Polyline2 with_nan = outline;
  with_nan[7].x() = std::nan("");
  CHECK(poisson_disk_fill(with_nan, r, clearance).empty());
}

TEST_CASE("a large region is seeded before refinement and meshed to the same bounds") {
  const double h = 0.1;
  const Polyline2 outline = star_outline(12.0, 6.0, h);
  CHECK(mesher_seeds(test::circle(5.0, 80), 0.5).empty());  // small: CGAL's refinement alone
  const std::vector<Eigen::Vector2d> seeds = mesher_seeds(outline, h);
  REQUIRE(seeds.size() > 10000);
  // Over the vertex budget: no seeds, and the refinement refuses the region as it did without them.
  CHECK(mesher_seeds(outline, h, 20000).empty());
  CHECK_THROWS_AS(mesh_polygon(outline, h, 20000), std::length_error);
  const PlanarMesh m = mesh_polygon(outline, h);
  // The seeds and the outline's points are all mesh vertices.
  auto key = [](const Eigen::Vector2d& p) { return std::pair{p.x(), p.y()}; };
  std::vector<std::pair<double, double>> have;
  for (const auto& p : m.vertices) have.push_back(key(p));
  std::sort(have.begin(), have.end());
  auto kept = [&](const std::vector<Eigen::Vector2d>& pts) {
    return std::all_of(pts.begin(), pts.end(), [&](const auto& p) { return std::binary_search(have.begin(), have.end(), key(p)); });
  };
  CHECK(kept(seeds));
  CHECK(kept(outline));
  // The seeds keep clear of the outline segments' diametral circles, so they split none: the refinement
  // alone splits a third of this star's (1,185 boundary edges for its 797 points), seeded 1,193.
  size_t on_boundary = 0;
  {
    std::vector<std::pair<int32_t, int32_t>> edges;
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) edges.emplace_back(std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3]));
    std::sort(edges.begin(), edges.end());
    for (size_t e = 0; e < edges.size(); ++e)
      if ((e == 0 || edges[e] != edges[e - 1]) && (e + 1 == edges.size() || edges[e] != edges[e + 1])) ++on_boundary;
  }
  CHECK(on_boundary < 1.55 * outline.size());
  // An outline of long segments (a square given by its corners) is not seeded: they would be encroached.
  const Polyline2 square{{0, 0}, {15, 0}, {15, 15}, {0, 15}};
  CHECK(mesher_seeds(square, h).empty());
  CHECK_FALSE(mesher_seeds(resample_closed(square, h), h).empty());
  double area = 0, longest = 0;
  for (const auto& t : m.triangles) {
    const double a = triangle_area(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]);
    CHECK(a > 0);
    area += a;
    for (int k = 0; k < 3; ++k) longest = std::max(longest, (m.vertices[t[k]] - m.vertices[t[(k + 1) % 3]]).norm());
  }
  CHECK(area == doctest::Approx(signed_area(outline)).epsilon(1e-9));
  CHECK(longest <= h * 1.01);
  // CGAL's shape bound is 20.7 degrees away from the outline's corners (refinement alone: 18.1 here).
  CHECK(smallest_angle_deg(m) > 18.0);
  // About as many vertices as refinement alone makes: its edges come out shorter than the bound, 2.20 x
  // the count of an equilateral mesh at h here (53,811 vertices), seeded 1.6% more.
  const double equilateral = 2.0 * signed_area(outline) / (std::sqrt(3.0) * h * h);
  CHECK(m.vertices.size() > 2.1 * equilateral);
  CHECK(m.vertices.size() < 2.35 * equilateral);
}

TEST_CASE("the mesher's vertex order follows the plane, and reordering keeps the mesh") {
  PlanarMesh m = mesh_polygon(test::circle(5.0, 80), 0.2);
  const int32_t n = static_cast<int32_t>(m.vertices.size());
  REQUIRE(n > 1000);
  // The same triangles as point triples, each turned to start at its smallest point.
  auto triples = [](const PlanarMesh& pm) {
    std::vector<std::array<double, 6>> out;
    for (const auto& t : pm.triangles) {
      int k = 0;
      for (int i = 1; i < 3; ++i)
        if (std::pair{pm.vertices[t[i]].x(), pm.vertices[t[i]].y()} < std::pair{pm.vertices[t[k]].x(), pm.vertices[t[k]].y()}) k = i;
      std::array<double, 6> r;
      for (int i = 0; i < 3; ++i) {
        r[2 * i] = pm.vertices[t[(k + i) % 3]].x();
        r[2 * i + 1] = pm.vertices[t[(k + i) % 3]].y();
      }
      out.push_back(r);
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  // Mean index distance between the ends of each triangle's edges.
  auto spread = [](const PlanarMesh& pm) {
    double sum = 0;
    for (const auto& t : pm.triangles)
      for (int k = 0; k < 3; ++k) sum += std::abs(t[k] - t[(k + 1) % 3]);
    return sum / (3.0 * pm.triangles.size());
  };
  CHECK(spread(m) < 0.02 * n);
  // Scramble the numbering (a fixed permutation), then order it again.
  PlanarMesh scrambled = m;
  std::vector<int32_t> to(n);
  for (int32_t i = 0; i < n; ++i) to[i] = static_cast<int32_t>((static_cast<int64_t>(i) * 7919) % n);
  REQUIRE(std::gcd(7919, n) == 1);
  for (int32_t i = 0; i < n; ++i) scrambled.vertices[to[i]] = m.vertices[i];
  for (auto& t : scrambled.triangles)
    for (int32_t& v : t) v = to[v];
  std::reverse(scrambled.triangles.begin(), scrambled.triangles.end());
  CHECK(spread(scrambled) > 0.2 * n);
  PlanarMesh ordered = scrambled;
  order_for_locality(ordered);
  CHECK(spread(ordered) < 0.02 * n);
  CHECK(triples(ordered) == triples(m));
  for (size_t f = 1; f < ordered.triangles.size(); ++f) {
    const auto& a = ordered.triangles[f - 1];
    const auto& b = ordered.triangles[f];
    CHECK(std::min({a[0], a[1], a[2]}) <= std::min({b[0], b[1], b[2]}));
  }
  // A point that is not finite is ordered somewhere, not converted out of range.
  PlanarMesh odd = m;
  odd.vertices[n / 2] = Eigen::Vector2d(std::nan(""), 1.0);
  order_for_locality(odd);
  CHECK(odd.vertices.size() == m.vertices.size());
  CHECK(std::count_if(odd.vertices.begin(), odd.vertices.end(), [](const auto& p) { return !p.allFinite(); }) == 1);
}

TEST_CASE("patch boundary loops run counter-clockwise and validity is checked") {
  const PlanarMesh pm = mesh_polygon(test::circle(2.0, 24), 0.6);
  std::vector<int32_t> ids(pm.vertices.size());
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int32_t>(i);
  Patch p = Patch::from_triangles(0, "disc", pm.vertices, pm.triangles, ids);
  const auto loops = p.boundary_loops();
  REQUIRE(loops.size() == 1);
  Polyline2 outline;
  for (int32_t v : loops[0]) outline.push_back(p.uv(v));
  CHECK(signed_area(outline) > 0);
  CHECK(p.validity_problem().empty());
  // Drag one interior vertex far outside: triangles fold.
  const auto flags = p.boundary_flags();
  int32_t inner = 0;
  while (flags[inner]) ++inner;
  p.set_uv(inner, {50.0, 50.0});
  CHECK_FALSE(p.validity_problem().empty());
}

TEST_CASE("a pillow compiles into a closed 3D mesh whose rest lengths come from the pattern") {
  Model m = test::pillow(3.0, 0.5);
  REQUIRE(m.pattern.patches.size() == 2);
  REQUIRE(m.pattern.seams.size() == 2);
  CHECK(m.validity_problem() == "");  // closed, every pattern edge a 3D edge, seams sewing one 3D vertex
  CHECK(m.pattern.max_seam_mismatch() == doctest::Approx(0.0));
  // A 3D edge's rest length is its pattern length (on the rim both sides' lengths, which are equal).
  const SimMesh& s = m.mesh;
  for (const auto& p : m.pattern.patches)
    for (const auto& t : p.triangles())
      for (int k = 0; k < 3; ++k) {
        const int32_t e = s.find_edge(p.vertex3d(t[k]), p.vertex3d(t[(k + 1) % 3]));
        REQUIRE(e >= 0);
        CHECK(s.rest[e] == doctest::Approx((p.uv(t[k]) - p.uv(t[(k + 1) % 3])).norm()).epsilon(1e-5));
      }
}

TEST_CASE("update_rest_lengths follows the pattern geometry") {
  Model m = test::pillow(3.0, 0.5);
  const float before = m.mesh.rest[0];
  for (auto& p : m.pattern.patches)
    for (int i = 0; i < p.num_vertices(); ++i) p.set_uv(i, 2.0 * p.uv(i));
  m.update_rest_lengths();
  CHECK(m.mesh.rest[0] == doctest::Approx(2.0f * before));
}

TEST_CASE("Laplacian relaxation holds the outline and spreads its move smoothly") {
  const PlanarMesh pm = mesh_polygon(test::circle(2.0, 40), 0.4);
  std::vector<uint8_t> fixed(pm.vertices.size(), 0);
  std::vector<int32_t> ids(pm.vertices.size());
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int32_t>(i);
  const Patch p = Patch::from_triangles(0, "disc", pm.vertices, pm.triangles, ids);
  const auto flags = p.boundary_flags();
  for (size_t i = 0; i < fixed.size(); ++i) fixed[i] = flags[i];
  LaplacianRelaxer relax(static_cast<int32_t>(pm.vertices.size()), pm.triangles, fixed);
  // Scaling the outline by 1.1 should scale the interior by about the same (a linear field is smooth).
  std::vector<Eigen::Vector2d> uv = pm.vertices;
  for (size_t i = 0; i < uv.size(); ++i)
    if (fixed[i]) uv[i] *= 1.1;
  relax.relax(pm.vertices, uv);
  for (size_t i = 0; i < uv.size(); ++i) {
    if (fixed[i]) CHECK(uv[i].isApprox(1.1 * pm.vertices[i]));
    else CHECK((uv[i] - 1.1 * pm.vertices[i]).norm() < 0.1);
  }
}
