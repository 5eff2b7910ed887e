#pragma once
// 2D polyline and polygon helpers used by strokes and patch outlines. Closed polylines are stored without
// repeating the first point.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <utility>
#include <vector>

namespace plushie {

using Polyline2 = std::vector<Eigen::Vector2d>;

double triangle_area(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);
double signed_area(const Polyline2& closed);  // > 0 when counter-clockwise
double perimeter(const Polyline2& closed);
Eigen::AlignedBox2d bounding_box(const Polyline2& pts);
double open_length(const Polyline2& open);
// Arc length from the first point to each point of an open polyline (0 first, open_length last).
std::vector<double> cumulative_lengths(const Polyline2& open);
// True when no two non-adjacent edges of the closed polygon touch (and it has >= 3 points).
bool is_simple_polygon(const Polyline2& closed);
// Indices of the edges (edge i runs from point i to i+1) that cross another edge of the closed polygon.
std::vector<int> crossing_edges(const Polyline2& closed);
// Indices (i, j), i < j, of the first pair of non-adjacent intersecting segments of an open polyline
// (segment i runs from point i to i+1), or (-1, -1) when it has none.
std::pair<int, int> first_self_intersection(const Polyline2& open);
// All pairs (i, j), i < j, of non-adjacent crossing segments (closed: segment n-1 joins the last point to
// the first).
std::vector<std::pair<int, int>> self_intersections(const Polyline2& pts, bool closed);
// The point where segments ab and cd cross (their midpoint region when parallel).
Eigen::Vector2d intersection_point(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                                   const Eigen::Vector2d& d);
// Cuts out the small loops a wobbling pen draws: where the polyline crosses itself and the stretch
// between the two crossing segments is at most max_loop long, that stretch is replaced by the crossing
// point (for a closed polyline, whichever side of the crossing is shorter).
Polyline2 remove_small_loops(const Polyline2& pts, double max_loop, bool closed);
// Evenly spaced points along the closed polygon, spacing about `spacing` (at least `min_points`).
Polyline2 resample_closed(const Polyline2& closed, double spacing, int min_points = 8);
// Drops consecutive points closer than eps (and the last point when it repeats the first).
Polyline2 remove_duplicates(const Polyline2& pts, double eps, bool closed);
// Arc-length position of each vertex of a closed polyline as a fraction of its perimeter (first is 0).
std::vector<double> arc_length_fractions(const Polyline2& closed);
// Moves the vertices along the closed polyline they form so that vertex k sits at arc-length fraction
// fractions[k] (measured from vertex 0, which stays put).
Polyline2 redistribute_closed(const Polyline2& closed, const std::vector<double>& fractions);
bool point_in_polygon(const Eigen::Vector2d& p, const Polyline2& closed);
// Closest distance from p to the closed polygon's edges.
double distance_to_polygon(const Eigen::Vector2d& p, const Polyline2& closed);
// The narrowest place of a closed polygon: the smallest distance from a vertex to an edge that lies more
// than `skip` away from it along the outline (nearer edges are the same side of the shape, not the
// opposite one). Returns the distance and the vertex; {inf, -1} when no edge is that far along.
// With `below` finite, only parts narrower than it are looked for (on a grid of that size: linear in the
// outline, where all pairs cost 9M distances at 3,000 points): the same answer when it is below, else
// {inf, -1}.
std::pair<double, int> narrowest_part(const Polyline2& closed, double skip, double below = INFINITY);
// A value per vertex of a polyline low-passed along it by arc length: Gaussian of standard deviation
// sigma (cm), each vertex weighted by the length of outline it stands for, so uneven spacing does not
// bias it; truncated at 3 sigma. A closed polyline wraps around; an open one renormalizes at its ends.
// It smooths values, not positions, so a curve moved by its smoothed gaps does not shrink.
std::vector<double> lowpass_along(const Polyline2& pts, const std::vector<double>& values, double sigma, bool closed);
// One pass of (1/4, 1/2, 1/4) smoothing of a closed polyline, blended by `weight` in [0, 1].
Polyline2 smooth_closed(const Polyline2& closed, double weight);

// Closest-point queries against a fixed closed polygon, or an open curve, bucketed on a uniform grid so
// that each query looks at the few nearby edges only.
class PolygonDistance {
 public:
  explicit PolygonDistance(Polyline2 closed) : PolygonDistance(std::move(closed), true) {}
  // closed = false: an open curve, its edges (pts[i], pts[i + 1]) for i < n - 1; its inside is its left
  // (the side a counter-clockwise outline's inside is on).
  PolygonDistance(Polyline2 pts, bool closed);
  bool closed() const { return closed_; }
  double distance(const Eigen::Vector2d& p) const;
  Eigen::Vector2d closest_point(const Eigen::Vector2d& p) const;
  // The index i of the edge (polygon[i], polygon[i + 1]) that holds the closest point, and that point.
  std::pair<int, Eigen::Vector2d> closest(const Eigen::Vector2d& p) const;
  // Positive inside the polygon (an open curve: on its left), negative outside.
  double signed_distance(const Eigen::Vector2d& p) const;
  // point_in_polygon's answer, from the edges of p's row of the grid only (the same test per edge); an
  // open curve: whether p is on its left.
  bool inside(const Eigen::Vector2d& p) const;
  const Polyline2& polygon() const { return poly_; }

 private:
  int num_edges() const { return closed_ ? static_cast<int>(poly_.size()) : static_cast<int>(poly_.size()) - 1; }
  // An open curve's side of p: true on its left (by the closest edge, or both edges at a shared vertex).
  bool left_of_open(const Eigen::Vector2d& p) const;

  Polyline2 poly_;
  bool closed_ = true;
  Eigen::Vector2d lo_, hi_;
  double cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<int> cell_start_, cell_edges_;
  std::vector<int> row_start_, row_edges_;  // per row of cells: the edges whose y-span meets it
};

// How a closed outline bends around its vertex nearest to p, over `reach` of arc on either side: the
// radius of the circle through the three points, positive where it bulges out (a tip), negative where
// it turns in (a notch), infinite where it is straight.
double bend_radius(const Polyline2& closed, const Eigen::Vector2d& p, double reach);

}  // namespace plushie
