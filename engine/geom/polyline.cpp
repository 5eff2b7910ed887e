#include "engine/geom/polyline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace plushie {

namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

int orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double v = cross(b - a, c - a);
  return (v > 0) - (v < 0);
}

bool on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= p.y() &&
         p.y() <= std::max(a.y(), b.y());
}

bool segments_intersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                        const Eigen::Vector2d& d) {
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && on_segment(a, b, c)) return true;
  if (o2 == 0 && on_segment(a, b, d)) return true;
  if (o3 == 0 && on_segment(c, d, a)) return true;
  if (o4 == 0 && on_segment(c, d, b)) return true;
  return false;
}

Eigen::Vector2d closest_on_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  double t = l2 > 0 ? (p - a).dot(ab) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return a + t * ab;
}

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (closest_on_segment(p, a, b) - p).norm();
}

// Sweep over segments sorted by their smallest x; calls hit(i, j) for each pair whose boxes overlap.
template <class Fn>
bool any_box_overlap(const Polyline2& pts, int nseg, bool closed, Fn&& test) {
  const int n = static_cast<int>(pts.size());
  auto seg_b = [&](int i) { return closed ? (i + 1) % n : i + 1; };
  std::vector<int> order(nseg);
  std::iota(order.begin(), order.end(), 0);
  auto xmin = [&](int i) { return std::min(pts[i].x(), pts[seg_b(i)].x()); };
  auto xmax = [&](int i) { return std::max(pts[i].x(), pts[seg_b(i)].x()); };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return xmin(a) < xmin(b); });
  for (int oi = 0; oi < nseg; ++oi) {
    const int i = order[oi];
    const double ximax = xmax(i);
    const double yimin = std::min(pts[i].y(), pts[seg_b(i)].y()), yimax = std::max(pts[i].y(), pts[seg_b(i)].y());
    for (int oj = oi + 1; oj < nseg && xmin(order[oj]) <= ximax; ++oj) {
      const int j = order[oj];
      const double yjmin = std::min(pts[j].y(), pts[seg_b(j)].y()), yjmax = std::max(pts[j].y(), pts[seg_b(j)].y());
      if (yjmax < yimin || yjmin > yimax) continue;
      if (test(std::min(i, j), std::max(i, j))) return true;
    }
  }
  return false;
}

}  // namespace

double triangle_area(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return 0.5 * cross(b - a, c - a);
}

double signed_area(const Polyline2& closed) {
  double a = 0.0;
  const size_t n = closed.size();
  for (size_t i = 0; i < n; ++i) a += cross(closed[i], closed[(i + 1) % n]);
  return 0.5 * a;
}

Eigen::AlignedBox2d bounding_box(const Polyline2& pts) {
  Eigen::AlignedBox2d box;
  for (const auto& p : pts) box.extend(p);
  return box;
}

double perimeter(const Polyline2& closed) {
  double l = 0.0;
  for (size_t i = 0; i < closed.size(); ++i) l += (closed[(i + 1) % closed.size()] - closed[i]).norm();
  return l;
}

double open_length(const Polyline2& open) {
  double l = 0.0;
  for (size_t i = 1; i < open.size(); ++i) l += (open[i] - open[i - 1]).norm();
  return l;
}

std::vector<double> cumulative_lengths(const Polyline2& open) {
  std::vector<double> s(open.size(), 0.0);
  for (size_t i = 1; i < open.size(); ++i) s[i] = s[i - 1] + (open[i] - open[i - 1]).norm();
  return s;
}

namespace {

// Edges of a closed polygon that touch a non-adjacent edge (or fold back onto a neighbour).
std::vector<int> crossing_edges_impl(const Polyline2& closed, bool stop_at_first) {
  const int n = static_cast<int>(closed.size());
  std::vector<int> hits;
  any_box_overlap(closed, n, true, [&](int i, int j) {
    bool hit;
    if (j == i + 1 || (i == 0 && j == n - 1)) {
      // Adjacent edges share a vertex; they only conflict when they fold back onto each other.
      const int shared = (j == i + 1) ? j : 0;
      const int a = (j == i + 1) ? i : n - 1;
      const int b = (j == i + 1) ? (j + 1) % n : 1;
      const Eigen::Vector2d u = closed[a] - closed[shared], v = closed[b] - closed[shared];
      hit = std::abs(cross(u, v)) <= 1e-14 * u.norm() * v.norm() && u.dot(v) > 0;
    } else {
      hit = segments_intersect(closed[i], closed[(i + 1) % n], closed[j], closed[(j + 1) % n]);
    }
    if (hit) {
      hits.push_back(i);
      hits.push_back(j);
    }
    return hit && stop_at_first;
  });
  std::sort(hits.begin(), hits.end());
  hits.erase(std::unique(hits.begin(), hits.end()), hits.end());
  return hits;
}

}  // namespace

bool is_simple_polygon(const Polyline2& closed) {
  return closed.size() >= 3 && crossing_edges_impl(closed, true).empty();
}

std::vector<int> crossing_edges(const Polyline2& closed) { return crossing_edges_impl(closed, false); }

std::vector<std::pair<int, int>> self_intersections(const Polyline2& pts, bool closed) {
  const int n = static_cast<int>(pts.size());
  const int nseg = closed ? n : n - 1;
  std::vector<std::pair<int, int>> out;
  if (nseg < 2) return out;
  any_box_overlap(pts, nseg, closed, [&](int i, int j) {
    if (j == i + 1 || (closed && i == 0 && j == nseg - 1)) return false;
    if (segments_intersect(pts[i], pts[(i + 1) % n], pts[j], pts[(j + 1) % n])) out.emplace_back(i, j);
    return false;
  });
  return out;
}

std::pair<int, int> first_self_intersection(const Polyline2& open) {
  std::pair<int, int> best{-1, -1};
  for (const auto& [i, j] : self_intersections(open, false))
    if (best.first < 0 || i < best.first || (i == best.first && j > best.second)) best = {i, j};
  return best;
}

Eigen::Vector2d intersection_point(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                                   const Eigen::Vector2d& d) {
  const Eigen::Vector2d r = b - a, s = d - c;
  const double den = cross(r, s);
  if (std::abs(den) < 1e-300) return 0.5 * (b + c);
  return a + std::clamp(cross(c - a, s) / den, 0.0, 1.0) * r;
}

Polyline2 remove_small_loops(const Polyline2& input, double max_loop, bool closed) {
  Polyline2 pts = input;
  for (int pass = 0; pass < 64; ++pass) {
    const int n = static_cast<int>(pts.size());
    std::vector<double> arc(n + 1, 0.0);  // arc[k]: length from point 0 to point k (arc[n]: closed total)
    for (int k = 1; k <= n; ++k) arc[k] = arc[k - 1] + (pts[k % n] - pts[k - 1]).norm();
    const double total = closed ? arc[n] : arc[n - 1];
    struct Cut {
      int i, j;       // crossing segments
      bool inner;     // remove points i+1..j (else keep only them: the outer side is the small one)
      double length;
    };
    std::vector<Cut> cuts;
    for (const auto& [i, j] : self_intersections(pts, closed)) {
      const double inner = arc[j] - arc[i + 1];
      const double outer = closed ? total - inner : INFINITY;
      if (std::min(inner, outer) <= max_loop) cuts.push_back({i, j, inner <= outer, std::min(inner, outer)});
    }
    if (cuts.empty()) break;
    std::sort(cuts.begin(), cuts.end(), [](const Cut& a, const Cut& b) { return a.length < b.length; });
    const Cut& outer_cut = cuts.front();
    if (!outer_cut.inner) {
      // The short side wraps around the start: keep the points between the crossings.
      Polyline2 kept{intersection_point(pts[outer_cut.i], pts[(outer_cut.i + 1) % n], pts[outer_cut.j],
                                        pts[(outer_cut.j + 1) % n])};
      kept.insert(kept.end(), pts.begin() + outer_cut.i + 1, pts.begin() + outer_cut.j + 1);
      pts = std::move(kept);
      continue;
    }
    // Cut every small inner loop that does not overlap one already taken, in one rebuild.
    std::vector<uint8_t> removed(n, 0);
    std::vector<std::pair<int, Eigen::Vector2d>> inserts;
    for (const Cut& c : cuts) {
      if (!c.inner) continue;
      bool clash = false;
      for (int k = c.i; k <= c.j + 1 && !clash; ++k) clash = removed[k % n];
      if (clash) continue;
      for (int k = c.i + 1; k <= c.j; ++k) removed[k] = 1;
      inserts.emplace_back(c.i, intersection_point(pts[c.i], pts[(c.i + 1) % n], pts[c.j], pts[(c.j + 1) % n]));
    }
    std::sort(inserts.begin(), inserts.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    Polyline2 next;
    size_t ins = 0;
    for (int k = 0; k < n; ++k) {
      if (!removed[k]) next.push_back(pts[k]);
      while (ins < inserts.size() && inserts[ins].first == k) next.push_back(inserts[ins++].second);
    }
    pts = std::move(next);
  }
  return pts;
}

Polyline2 resample_closed(const Polyline2& closed, double spacing, int min_points) {
  const double total = perimeter(closed);
  const int n = std::max(min_points, static_cast<int>(std::lround(total / spacing)));
  const double step = total / n;
  Polyline2 out;
  out.reserve(n);
  size_t seg = 0;
  double seg_start = 0.0;  // arc length at closed[seg]
  for (int k = 0; k < n; ++k) {
    const double s = k * step;
    while (true) {
      const double len = (closed[(seg + 1) % closed.size()] - closed[seg]).norm();
      if (s <= seg_start + len || seg + 1 >= closed.size()) {
        const double t = len > 0 ? std::clamp((s - seg_start) / len, 0.0, 1.0) : 0.0;
        out.push_back(closed[seg] + t * (closed[(seg + 1) % closed.size()] - closed[seg]));
        break;
      }
      seg_start += len;
      ++seg;
    }
  }
  return out;
}

Polyline2 remove_duplicates(const Polyline2& pts, double eps, bool closed) {
  Polyline2 out;
  for (const auto& p : pts)
    if (out.empty() || (p - out.back()).norm() > eps) out.push_back(p);
  while (closed && out.size() > 1 && (out.front() - out.back()).norm() <= eps) out.pop_back();
  return out;
}

std::vector<double> arc_length_fractions(const Polyline2& closed) {
  const size_t n = closed.size();
  std::vector<double> f(n, 0.0);
  for (size_t i = 1; i < n; ++i) f[i] = f[i - 1] + (closed[i] - closed[i - 1]).norm();
  const double total = f[n - 1] + (closed[0] - closed[n - 1]).norm();
  if (total > 0)
    for (double& v : f) v /= total;
  return f;
}

Polyline2 redistribute_closed(const Polyline2& closed, const std::vector<double>& fractions) {
  const size_t n = closed.size();
  const std::vector<double> have = arc_length_fractions(closed);
  Polyline2 out(n);
  size_t seg = 0;  // closed[seg] .. closed[seg+1] holds the current target
  for (size_t k = 0; k < n; ++k) {
    const double t = fractions[k];
    while (seg + 1 < n && have[seg + 1] < t) ++seg;
    const double a = have[seg], b = seg + 1 < n ? have[seg + 1] : 1.0;
    const double u = b > a ? std::clamp((t - a) / (b - a), 0.0, 1.0) : 0.0;
    out[k] = closed[seg] + u * (closed[(seg + 1) % n] - closed[seg]);
  }
  return out;
}

bool point_in_polygon(const Eigen::Vector2d& p, const Polyline2& closed) {
  bool inside = false;
  const size_t n = closed.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const auto& a = closed[i];
    const auto& b = closed[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

double distance_to_polygon(const Eigen::Vector2d& p, const Polyline2& closed) {
  double best = INFINITY;
  for (size_t i = 0; i < closed.size(); ++i)
    best = std::min(best, point_segment_distance(p, closed[i], closed[(i + 1) % closed.size()]));
  return best;
}

std::pair<double, int> narrowest_part(const Polyline2& closed, double skip, double below) {
  const int n = static_cast<int>(closed.size());
  std::vector<double> at(n + 1, 0.0);  // arc length at each vertex, at[n] = perimeter
  for (int i = 0; i < n; ++i) at[i + 1] = at[i] + (closed[(i + 1) % n] - closed[i]).norm();
  const double total = at[n];
  std::pair<double, int> best{INFINITY, -1};
  // The distance from vertex i to edge j, unless j is within `skip` of i along the outline.
  auto width = [&](int i, int j) -> double {
    // Arc distance from vertex i to the nearer end of edge j, the short way round.
    auto along = [&](double s) { const double d = std::abs(s - at[i]); return std::min(d, total - d); };
    if (std::min(along(at[j]), along(at[j + 1])) <= skip) return INFINITY;
    return point_segment_distance(closed[i], closed[j], closed[(j + 1) % n]);
  };
  if (!(below < INFINITY) || n == 0) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (const double d = width(i, j); d < best.first) best = {d, i};
    return best;
  }
  // Edges nearer than `below` to a vertex meet the 3 x 3 cells around it when cells are at least that big.
  const Eigen::AlignedBox2d box = bounding_box(closed);
  const double cell = std::max({below, box.sizes().maxCoeff() / 2048.0, 1e-12});
  const int nx = static_cast<int>(box.sizes().x() / cell) + 1, ny = static_cast<int>(box.sizes().y() / cell) + 1;
  auto cell_of = [&](double v, double lo, int count) {
    return std::clamp(static_cast<int>(std::floor((v - lo) / cell)), 0, count - 1);
  };
  std::vector<int> start(static_cast<size_t>(nx) * ny + 1, 0), edges;
  auto cells_of_edge = [&](int j, auto&& visit) {
    const Eigen::Vector2d a = closed[j], b = closed[(j + 1) % n];
    for (int y = cell_of(std::min(a.y(), b.y()), box.min().y(), ny); y <= cell_of(std::max(a.y(), b.y()), box.min().y(), ny); ++y)
      for (int x = cell_of(std::min(a.x(), b.x()), box.min().x(), nx); x <= cell_of(std::max(a.x(), b.x()), box.min().x(), nx); ++x)
        visit(static_cast<size_t>(y) * nx + x);
  };
  for (int j = 0; j < n; ++j) cells_of_edge(j, [&](size_t c) { ++start[c + 1]; });
  for (size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  edges.resize(start.back());
  std::vector<int> next(start.begin(), start.end() - 1);
  for (int j = 0; j < n; ++j) cells_of_edge(j, [&](size_t c) { edges[next[c]++] = j; });
  for (int i = 0; i < n; ++i) {
    const int cx = cell_of(closed[i].x(), box.min().x(), nx), cy = cell_of(closed[i].y(), box.min().y(), ny);
    double nearest = INFINITY;  // the minimum over the same edges as the full search, where it is below
    for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, ny - 1); ++y)
      for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, nx - 1); ++x) {
        const size_t c = static_cast<size_t>(y) * nx + x;
        for (int k = start[c]; k < start[c + 1]; ++k) nearest = std::min(nearest, width(i, edges[k]));
      }
    if (nearest < below && nearest < best.first) best = {nearest, i};
  }
  return best;
}

std::vector<double> lowpass_along(const Polyline2& pts, const std::vector<double>& values, double sigma, bool closed) {
  const size_t n = pts.size();
  if (n < 2 || !(sigma > 0)) return values;
  // Arc length of each vertex and the length of outline it stands for (half of each edge beside it).
  std::vector<double> s(n, 0.0), len(n, 0.0);
  for (size_t i = 1; i < n; ++i) s[i] = s[i - 1] + (pts[i] - pts[i - 1]).norm();
  const double total = closed ? s[n - 1] + (pts[0] - pts[n - 1]).norm() : s[n - 1];
  for (size_t i = 0; i + 1 < n; ++i) {
    const double e = s[i + 1] - s[i];
    len[i] += 0.5 * e;
    len[i + 1] += 0.5 * e;
  }
  if (closed) {
    len[n - 1] += 0.5 * (total - s[n - 1]);
    len[0] += 0.5 * (total - s[n - 1]);
  }
  const double reach = 3.0 * sigma, inv = 1.0 / (2.0 * sigma * sigma);
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) {
    double wsum = len[i], vsum = len[i] * values[i];
    // Walk each way until 3 sigma (or, closed, halfway round: each vertex is counted once).
    for (int dir : {-1, 1}) {
      double dist = 0.0;
      size_t j = i;
      const size_t max_steps = closed ? (dir > 0 ? n / 2 : (n - 1) / 2) : (dir > 0 ? n - 1 - i : i);
      for (size_t steps = 1; steps <= max_steps; ++steps) {
        const size_t next = dir > 0 ? (j + 1) % n : (j + n - 1) % n;
        dist += (pts[next] - pts[j]).norm();
        if (dist > reach) break;
        const double w = len[next] * std::exp(-dist * dist * inv);
        wsum += w;
        vsum += w * values[next];
        j = next;
      }
    }
    out[i] = wsum > 0 ? vsum / wsum : values[i];
  }
  return out;
}

Polyline2 smooth_closed(const Polyline2& closed, double weight) {
  const size_t n = closed.size();
  Polyline2 out(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d avg = 0.25 * closed[(i + n - 1) % n] + 0.5 * closed[i] + 0.25 * closed[(i + 1) % n];
    out[i] = (1.0 - weight) * closed[i] + weight * avg;
  }
  return out;
}

PolygonDistance::PolygonDistance(Polyline2 pts, bool closed) : poly_(std::move(pts)), closed_(closed) {
  if (poly_.empty() || (!closed_ && poly_.size() < 2)) throw std::invalid_argument("PolygonDistance: too few points");
  const int n = static_cast<int>(poly_.size());
  const int edges = num_edges();
  Eigen::Vector2d lo = poly_[0], hi = poly_[0];
  double mean_len = 0.0;
  for (int i = 0; i < n; ++i) {
    lo = lo.cwiseMin(poly_[i]);
    hi = hi.cwiseMax(poly_[i]);
  }
  for (int i = 0; i < edges; ++i) mean_len += (poly_[(i + 1) % n] - poly_[i]).norm();
  mean_len /= edges;
  const Eigen::Vector2d ext = hi - lo;
  cell_ = std::max({mean_len * 4.0, ext.maxCoeff() / 256.0, 1e-9});
  lo_ = lo;
  nx_ = static_cast<int>(ext.x() / cell_) + 1;
  ny_ = static_cast<int>(ext.y() / cell_) + 1;
  std::vector<std::vector<int>> cells(static_cast<size_t>(nx_) * ny_);
  for (int i = 0; i < edges; ++i) {
    const Eigen::Vector2d a = poly_[i], b = poly_[(i + 1) % n];
    const int x0 = static_cast<int>((std::min(a.x(), b.x()) - lo_.x()) / cell_);
    const int x1 = static_cast<int>((std::max(a.x(), b.x()) - lo_.x()) / cell_);
    const int y0 = static_cast<int>((std::min(a.y(), b.y()) - lo_.y()) / cell_);
    const int y1 = static_cast<int>((std::max(a.y(), b.y()) - lo_.y()) / cell_);
    for (int cx = std::max(0, x0); cx <= std::min(nx_ - 1, x1); ++cx)
      for (int cy = std::max(0, y0); cy <= std::min(ny_ - 1, y1); ++cy) cells[cy * nx_ + cx].push_back(i);
  }
  cell_start_.assign(cells.size() + 1, 0);
  for (size_t c = 0; c < cells.size(); ++c) cell_start_[c + 1] = cell_start_[c] + static_cast<int>(cells[c].size());
  for (const auto& c : cells) cell_edges_.insert(cell_edges_.end(), c.begin(), c.end());
  hi_ = hi;
  row_start_.assign(static_cast<size_t>(ny_) + 1, 0);
  auto rows_of = [&](int i) {
    const double a = poly_[i].y(), b = poly_[(i + 1) % n].y();
    return std::pair{std::clamp(static_cast<int>((std::min(a, b) - lo_.y()) / cell_), 0, ny_ - 1),
                     std::clamp(static_cast<int>((std::max(a, b) - lo_.y()) / cell_), 0, ny_ - 1)};
  };
  for (int i = 0; i < edges; ++i) {
    const auto [r0, r1] = rows_of(i);
    for (int r = r0; r <= r1; ++r) ++row_start_[r + 1];
  }
  for (int r = 0; r < ny_; ++r) row_start_[r + 1] += row_start_[r];
  row_edges_.resize(row_start_[ny_]);
  std::vector<int> next(row_start_.begin(), row_start_.end() - 1);
  for (int i = 0; i < edges; ++i) {
    const auto [r0, r1] = rows_of(i);
    for (int r = r0; r <= r1; ++r) row_edges_[next[r]++] = i;
  }
}

bool PolygonDistance::inside(const Eigen::Vector2d& p) const {
  if (!closed_) return left_of_open(p);
  // Only an edge whose y-span holds p.y can cross the ray, and such an edge is in p's row.
  if (!(p.y() >= lo_.y() && p.y() <= hi_.y())) return false;
  const int n = static_cast<int>(poly_.size());
  const int r = std::clamp(static_cast<int>((p.y() - lo_.y()) / cell_), 0, ny_ - 1);
  bool in = false;
  for (int k = row_start_[r]; k < row_start_[r + 1]; ++k) {
    const int e = row_edges_[k];
    const auto& a = poly_[(e + 1) % n];  // as point_in_polygon pairs them: a = closed[i], b = closed[i - 1]
    const auto& b = poly_[e];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

double PolygonDistance::distance(const Eigen::Vector2d& p) const { return (closest_point(p) - p).norm(); }

Eigen::Vector2d PolygonDistance::closest_point(const Eigen::Vector2d& p) const { return closest(p).second; }

std::pair<int, Eigen::Vector2d> PolygonDistance::closest(const Eigen::Vector2d& p) const {
  const int n = static_cast<int>(poly_.size());
  const int cx = static_cast<int>(std::floor((p.x() - lo_.x()) / cell_));
  const int cy = static_cast<int>(std::floor((p.y() - lo_.y()) / cell_));
  double best = INFINITY;
  Eigen::Vector2d best_q = poly_[0];
  int best_edge = 0;
  auto consider = [&](int i) {
    const Eigen::Vector2d q = closest_on_segment(p, poly_[i], poly_[(i + 1) % n]);
    const double d = (q - p).norm();
    if (d < best) {
      best = d;
      best_q = q;
      best_edge = i;
    }
  };
  if (cx < -2 || cy < -2 || cx > nx_ + 1 || cy > ny_ + 1) {
    for (int i = 0; i < num_edges(); ++i) consider(i);
    return {best_edge, best_q};
  }
  // Grow rings of cells until the ring's inner distance exceeds the best found.
  for (int r = 0;; ++r) {
    if (best < (r - 1) * cell_) break;
    // The ring's cells only (its two full columns, the top and bottom cell of the others), inside the grid.
    bool any_cell = false;
    auto visit = [&](int gx, int gy) {
      if (gy < 0 || gy >= ny_) return;
      any_cell = true;
      const int c = gy * nx_ + gx;
      for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) consider(cell_edges_[k]);
    };
    for (int gx = std::max(cx - r, 0); gx <= std::min(cx + r, nx_ - 1); ++gx) {
      if (std::abs(gx - cx) == r) {
        for (int gy = std::max(cy - r, 0); gy <= std::min(cy + r, ny_ - 1); ++gy) visit(gx, gy);
      } else {
        visit(gx, cy - r);
        visit(gx, cy + r);
      }
    }
    const bool beyond_grid = cx - r < 0 && cy - r < 0 && cx + r >= nx_ && cy + r >= ny_;
    if (!any_cell && beyond_grid) break;
  }
  return {best_edge, best_q};
}

double PolygonDistance::signed_distance(const Eigen::Vector2d& p) const {
  const double d = distance(p);
  return inside(p) ? d : -d;
}

bool PolygonDistance::left_of_open(const Eigen::Vector2d& p) const {
  // The side by the closest edge's left normal; where the closest point is a vertex two edges share, by
  // the sum of both edges' normals (an edge alone misjudges the points beyond a corner).
  const auto [e, q] = closest(p);
  const int n = static_cast<int>(poly_.size());
  auto left_normal = [&](int i) {
    const Eigen::Vector2d t = poly_[i + 1] - poly_[i];
    const double l = t.norm();
    return l > 0 ? Eigen::Vector2d(-t.y() / l, t.x() / l) : Eigen::Vector2d(0, 0);
  };
  // Whether the closest point is an end of the edge, by p's parameter along it (the point itself, a + t (b
  // - a) rounded, need not equal the end exactly).
  const Eigen::Vector2d d = poly_[e + 1] - poly_[e];
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? (p - poly_[e]).dot(d) / len2 : 0.0;
  Eigen::Vector2d normal = left_normal(e);
  if (t <= 0.0 && e > 0) normal += left_normal(e - 1);
  if (t >= 1.0 && e + 2 < n) normal += left_normal(e + 1);
  return (p - q).dot(normal) > 0;
}

double bend_radius(const Polyline2& poly, const Eigen::Vector2d& p, double reach) {
  const size_t n = poly.size();
  if (n < 3) return std::numeric_limits<double>::infinity();
  size_t at = 0;
  for (size_t k = 1; k < n; ++k)
    if ((poly[k] - p).squaredNorm() < (poly[at] - p).squaredNorm()) at = k;
  auto walk = [&](size_t step) {
    size_t k = at;
    for (double len = 0; len < reach;) {
      const size_t next = (k + step) % n;
      len += (poly[next] - poly[k]).norm();
      k = next;
      if (k == at) break;
    }
    return poly[k];
  };
  const Eigen::Vector2d a = walk(n - 1), b = poly[at], c = walk(1);
  const double cross = (b - a).x() * (c - b).y() - (b - a).y() * (c - b).x();
  if (cross == 0) return std::numeric_limits<double>::infinity();
  const double radius = (a - b).norm() * (b - c).norm() * (c - a).norm() / (2.0 * std::abs(cross));
  return (cross > 0) == (signed_area(poly) > 0) ? radius : -radius;
}

}  // namespace plushie
