#include "engine/geom/polyline.hpp"
#include "engine/geom/outline_repair.hpp"
#include "engine/geom/triangle_locator.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "support/fixtures.hpp"

using plushie::Polyline2;

TEST_CASE("signed area and perimeter") {
  const Polyline2 sq{{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  CHECK(plushie::signed_area(sq) == doctest::Approx(4.0));
  Polyline2 cw(sq.rbegin(), sq.rend());
  CHECK(plushie::signed_area(cw) == doctest::Approx(-4.0));
  CHECK(plushie::perimeter(sq) == doctest::Approx(8.0));
}

TEST_CASE("the bend radius tells a tip from a notch, either way round") {
  // An ellipse with semi-axes 12 and 1.2: radius of curvature b^2 / a = 0.12 at its ends, a^2 / b = 120
  // at the middle of its long sides.
  Polyline2 e;
  for (int i = 0; i < 2000; ++i) {
    const double a = 2 * M_PI * i / 2000;
    e.emplace_back(12.0 * std::cos(a), 1.2 * std::sin(a));
  }
  CHECK(plushie::bend_radius(e, {12.1, 0.0}, 0.02) == doctest::Approx(0.12).epsilon(0.05));
  CHECK(plushie::bend_radius(e, {0.0, 1.3}, 0.5) == doctest::Approx(120.0).epsilon(0.05));
  const Polyline2 reversed(e.rbegin(), e.rend());
  CHECK(plushie::bend_radius(reversed, {12.1, 0.0}, 0.02) == doctest::Approx(0.12).epsilon(0.05));
  // A notch: the square's concave corner of an L shape turns inwards.
  const Polyline2 l{{0, 0}, {10, 0}, {10, 3}, {3, 3}, {3, 10}, {0, 10}};
  CHECK(plushie::bend_radius(plushie::resample_closed(l, 0.1, 12), {3, 3}, 0.5) < 0);
  CHECK(plushie::bend_radius(plushie::resample_closed(l, 0.1, 12), {10, 0}, 0.5) > 0);
  CHECK(plushie::bend_radius(Polyline2{{0, 0}, {1, 0}}, {0, 0}, 1.0) == std::numeric_limits<double>::infinity());
}

TEST_CASE("simple polygons and crossings") {
  CHECK(plushie::is_simple_polygon({{0, 0}, {2, 0}, {2, 2}, {0, 2}}));
  const Polyline2 bowtie{{0, 0}, {2, 2}, {2, 0}, {0, 2}};
  CHECK_FALSE(plushie::is_simple_polygon(bowtie));
  const auto hits = plushie::crossing_edges(bowtie);
  CHECK(hits == std::vector<int>{0, 2});
  CHECK_FALSE(plushie::is_simple_polygon({{0, 0}, {1, 0}}));
  // A spike that folds back onto its own edge.
  CHECK_FALSE(plushie::is_simple_polygon({{0, 0}, {2, 0}, {1, 0}, {1, 1}}));
}

TEST_CASE("first self-intersection of an open polyline") {
  const Polyline2 loop{{0, 0}, {4, 0}, {4, 4}, {2, 4}, {2, -1}};
  const auto [i, j] = plushie::first_self_intersection(loop);
  CHECK(i == 0);
  CHECK(j == 3);
  CHECK(plushie::first_self_intersection(Polyline2{{0, 0}, {1, 0}, {2, 1}}).first == -1);
}

TEST_CASE("resampling spaces points evenly along the outline") {
  const auto c = plushie::test::circle(5.0, 7);
  const auto r = plushie::resample_closed(c, 0.5);
  const double step = plushie::perimeter(c) / r.size();
  CHECK(std::abs(step - 0.5) < 0.05);
  for (size_t i = 0; i < r.size(); ++i)
    CHECK((r[(i + 1) % r.size()] - r[i]).norm() == doctest::Approx(step).epsilon(0.3));
}

TEST_CASE("duplicates are dropped, including a repeated first point") {
  const auto r = plushie::remove_duplicates({{0, 0}, {0, 0}, {1, 0}, {1, 1}, {0, 0}}, 1e-9, true);
  CHECK(r.size() == 3);
}

TEST_CASE("grid distance queries agree with brute force") {
  const auto c = plushie::resample_closed(plushie::test::circle(3.0, 40), 0.2);
  const plushie::PolygonDistance d(c);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-6, 6);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector2d p(u(rng), u(rng));
    CHECK(d.distance(p) == doctest::Approx(plushie::distance_to_polygon(p, c)).epsilon(1e-12));
    CHECK((d.signed_distance(p) > 0) == plushie::point_in_polygon(p, c));
  }
  const Eigen::Vector2d far(1e4, -3e3);
  CHECK(d.distance(far) == doctest::Approx(plushie::distance_to_polygon(far, c)));
}

TEST_CASE("redistribution puts vertices back at their arc-length fractions") {
  const Polyline2 sq{{0, 0}, {1, 0}, {2, 0}, {2, 2}, {0, 2}};
  const auto f = plushie::arc_length_fractions(sq);
  CHECK(f[1] == doctest::Approx(0.125));
  const std::vector<double> even{0.0, 0.25, 0.5, 0.75, 0.9};
  const auto r = plushie::redistribute_closed(sq, even);
  CHECK(r[0].isApprox(Eigen::Vector2d(0, 0)));
  CHECK(r[1].isApprox(Eigen::Vector2d(2, 0)));
  CHECK(r[2].isApprox(Eigen::Vector2d(2, 2)));
  CHECK(r[3].isApprox(Eigen::Vector2d(0, 2)));
  CHECK(r[4].isApprox(Eigen::Vector2d(0, 0.8)));
}

TEST_CASE("small loops of a wobbling pen are cut out, large ones kept") {
  // A line with a small curl in the middle: 0,0 -> 4,0, a loop of 0.6 around x = 2, then on to 8,0.
  const Polyline2 curl{{0, 0}, {2.2, 0}, {2.2, 0.3}, {1.9, 0.3}, {1.9, -0.3}, {8, -0.3}};
  const Polyline2 cut = plushie::remove_small_loops(curl, 2.0, false);
  CHECK(plushie::first_self_intersection(cut).first == -1);
  CHECK(cut.front().isApprox(curl.front()));
  CHECK(cut.back().isApprox(curl.back()));
  CHECK(plushie::remove_small_loops(curl, 0.5, false).size() == curl.size());  // loop longer than allowed
  // A figure eight: both lobes are half the stroke, nothing is small.
  Polyline2 eight;
  for (int i = 0; i < 80; ++i) {
    const double t = 2 * M_PI * i / 80;
    eight.emplace_back(5 * std::sin(t), 5 * std::sin(t) * std::cos(t));
  }
  CHECK(plushie::remove_small_loops(eight, 1.0, true).size() == eight.size());
}

TEST_CASE("a moved outline is repaired into the simple region it winds around, without slivers or cracks") {
  using plushie::repair_outline;
  // A 10 x 10 square whose top edge swung past its right one (a swallowtail at a corner): the two
  // crossing edges make a small loop outside the square.
  const Polyline2 swallowtail{{0, 0}, {10, 0}, {10, 11}, {11, 10}, {0, 10}};
  REQUIRE_FALSE(plushie::is_simple_polygon(swallowtail));
  const Polyline2 fixed = repair_outline(swallowtail, 0.2);
  REQUIRE(fixed.size() >= 3);
  CHECK(plushie::is_simple_polygon(fixed));
  CHECK(plushie::signed_area(fixed) > 0);
  CHECK(plushie::signed_area(fixed) == doctest::Approx(100.0).epsilon(0.02));
  // A spike 0.1 wide sticking 5 out of the square is opened away at width 1; a crack 0.1 wide cut 5 into
  // it is closed; a wider spike (2) stays.
  const Polyline2 spike{{0, 0}, {10, 0}, {10, 5}, {15, 5}, {15, 5.1}, {10, 5.1}, {10, 10}, {0, 10}};
  CHECK(plushie::bounding_box(repair_outline(spike, 1.0)).max().x() == doctest::Approx(10.0).epsilon(0.01));
  const Polyline2 crack{{0, 0}, {10, 0}, {10, 5}, {5, 5}, {5, 5.1}, {10, 5.1}, {10, 10}, {0, 10}};
  CHECK(plushie::signed_area(repair_outline(crack, 1.0)) == doctest::Approx(100.0).epsilon(0.01));
  const Polyline2 wide{{0, 0}, {10, 0}, {10, 4}, {15, 4}, {15, 6}, {10, 6}, {10, 10}, {0, 10}};
  CHECK(plushie::bounding_box(repair_outline(wide, 1.0)).max().x() == doctest::Approx(15.0).epsilon(0.01));
  // Far from the origin the result keeps its precision; a strip narrower than the width leaves nothing.
  Polyline2 far = swallowtail;
  for (auto& p : far) p += Eigen::Vector2d(5000, -7000);
  CHECK(plushie::signed_area(repair_outline(far, 0.2)) == doctest::Approx(100.0).epsilon(0.02));
  CHECK(repair_outline({{0, 0}, {10, 0}, {10, 0.1}, {0, 0.1}}, 1.0).empty());
}

TEST_CASE("the triangle locator finds the triangle under a point, or the nearest point of the mesh") {
  using plushie::TriangleLocator;
  const std::vector<Eigen::Vector2d> uv = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const std::vector<std::array<int32_t, 3>> tris = {{0, 1, 2}, {0, 2, 3}};
  const TriangleLocator locator(uv, tris, 0.1);
  auto point_of = [&](const TriangleLocator::Hit& h) {
    Eigen::Vector2d q(0, 0);
    for (int c = 0; c < 3; ++c) q += h.weights[c] * uv[tris[h.triangle][c]];
    return q;
  };
  const auto inside = locator.locate({0.8, 0.3});
  CHECK(inside.triangle == 0);
  CHECK((point_of(inside) - Eigen::Vector2d(0.8, 0.3)).norm() < 1e-12);
  CHECK(inside.weights.sum() == doctest::Approx(1.0));
  const auto upper = locator.locate({0.2, 0.7});
  CHECK(upper.triangle == 1);
  // Outside, far from the grid: the nearest point of the mesh, on its right edge or its top corner.
  const auto right = locator.locate({5.0, 0.5});
  REQUIRE(right.triangle == 0);
  CHECK((point_of(right) - Eigen::Vector2d(1.0, 0.5)).norm() < 1e-12);
  const auto corner = locator.locate({-3.0, 7.0});
  REQUIRE(corner.triangle >= 0);
  CHECK((point_of(corner) - Eigen::Vector2d(0.0, 1.0)).norm() < 1e-12);
  CHECK(locator.locate({std::numeric_limits<double>::quiet_NaN(), 0.0}).triangle == -1);
  const std::vector<std::array<int32_t, 3>> none;
  CHECK(TriangleLocator(uv, none, 0.1).locate({0.5, 0.5}).triangle == -1);
}

TEST_CASE("the distance grid's inside test answers as point_in_polygon does, on and off the grid") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-14.0, 14.0);
  std::vector<Polyline2> shapes = {plushie::test::circle(10.0, 400)};
  // A star with axis-parallel runs and repeated y values: the edge cases of the crossing test.
  Polyline2 star;
  for (int i = 0; i < 10; ++i) {
    const double a = 2 * std::numbers::pi * i / 10, r = i % 2 ? 4.0 : 11.0;
    star.emplace_back(std::round(r * std::cos(a)), std::round(r * std::sin(a)));
  }
  shapes.push_back(star);
  shapes.push_back({{0, 0}, {6, 0}, {6, 2}, {2, 2}, {2, 4}, {6, 4}, {6, 6}, {0, 6}});
  for (const auto& shape : shapes) {
    const plushie::PolygonDistance grid(shape);
    int inside = 0;
    for (int k = 0; k < 20000; ++k) {
      Eigen::Vector2d p(u(rng), u(rng));
      if (k % 4 == 0) p.y() = shape[k % shape.size()].y();  // on a vertex's height
      const bool expect = plushie::point_in_polygon(p, shape);
      REQUIRE(grid.inside(p) == expect);
      inside += expect;
    }
    CHECK(inside > 1000);
    CHECK_FALSE(grid.inside({std::numeric_limits<double>::quiet_NaN(), 1.0}));
    CHECK_FALSE(grid.inside({0.0, 1e9}));
  }
}

TEST_CASE("the distance grid names the edge that holds the closest point, as a full search does") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-16.0, 16.0);
  const Polyline2 shape = plushie::test::circle(10.0, 300);
  const plushie::PolygonDistance grid(shape);
  const int n = static_cast<int>(shape.size());
  for (int k = 0; k < 5000; ++k) {
    const Eigen::Vector2d p(u(rng), u(rng));
    int best = 0;
    double best_d = INFINITY;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d a = shape[i], b = shape[(i + 1) % n];
      const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      const double d = (a + t * (b - a) - p).norm();
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    const auto [edge, q] = grid.closest(p);
    REQUIRE((q - p).norm() == doctest::Approx(best_d).epsilon(1e-12));
    // Ties (a vertex shared by two edges) may name either edge.
    CHECK((edge == best || (q - shape[(best + 1) % n]).norm() < 1e-9 || (q - shape[best]).norm() < 1e-9));
    CHECK((q - grid.closest_point(p)).norm() == 0.0);
  }
  // Far off the grid, every edge is searched.
  CHECK(grid.closest({1e6, 0.0}).first == 0);
}

TEST_CASE("the narrowest part below a width is the full search's answer, found on a grid") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> wobble(-0.3, 0.3);
  int found = 0, none = 0;
  for (int shape = 0; shape < 6; ++shape) {
    // A dumbbell whose neck narrows from shape to shape, with a wobbly outline.
    Polyline2 p;
    const double neck = 0.05 + 0.25 * shape;
    for (int i = 0; i < 600; ++i) {
      const double a = 2 * std::numbers::pi * i / 600;
      const double r = 3.0 + wobble(rng) * 0.01;
      const double squeeze = 1.0 - (1.0 - neck / 3.0) * std::exp(-std::pow(std::cos(a) * 4.0, 2));
      p.emplace_back(2.0 * r * std::cos(a), r * std::sin(a) * squeeze);
    }
    const auto full = plushie::narrowest_part(p, 0.2);
    for (double below : {0.1, 0.5, 1.0, 2.0}) {
      const auto fast = plushie::narrowest_part(p, 0.2, below);
      if (full.first < below) {
        ++found;
        CHECK(fast.first == full.first);
        CHECK(fast.second == full.second);
      } else {
        ++none;
        CHECK(fast.first == INFINITY);
        CHECK(fast.second == -1);
      }
    }
  }
  CHECK(found >= 6);  // both answers were asked for
  CHECK(none >= 6);
}
