#include "engine/geom/mesher.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "engine/geom/polyline.hpp"

namespace plushie {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
// Each vertex carries its index in the output mesh (-1 until it is numbered): the extraction then needs no
// map from handles (an unordered_map took 0.12 s for a 90k-vertex patch).
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K, CGAL::Triangulation_vertex_base_with_info_2<int32_t, K>>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
// A region expected to need more vertices than this is seeded before CGAL refines it (poisson_disk_fill).
constexpr double kSeededFrom = 20000;
constexpr double kSeededUpTo = 1e6;
// The seeds' spacing over the edge bound: Bridson's candidates lie between r and 2 r from the point they
// grow from, so the edges to it stay within the bound. Refinement fills the gaps the dart throwing leaves.
constexpr double kSeedSpacing = 0.5;
// Seeds keep this far (over the edge bound) from the outline's points, which are about one bound apart:
// then none falls inside an outline segment's diametral circle, so the seeds split no segment (the
// refinement splits about as many as without them).
constexpr double kSeedClearance = 0.72;
constexpr int kSeedTries = 10;  // candidates per active point: 30 (Bridson's) seeds 3% more, at 2.5 x the time

}  // namespace

std::vector<Eigen::Vector2d> poisson_disk_fill(const std::vector<Eigen::Vector2d>& outline, double r, double clearance,
                                               size_t max_cells) {
  if (outline.size() < 3 || !(r > 0) || !(clearance >= r) || !std::isfinite(clearance)) return {};
  Eigen::Vector2d lo = outline[0], hi = outline[0];
  for (const auto& p : outline) {
    if (!p.allFinite()) return {};
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // A background grid of cells r / sqrt(2) across: each holds at most one seed. Its cell counts, and the
  // clearance in cells, stay well inside int.
  const double cell = r / std::sqrt(2.0);
  const double wx = (hi.x() - lo.x()) / cell + 1.0, wy = (hi.y() - lo.y()) / cell + 1.0;
  constexpr double kMostCells = 1u << 30;
  if (!(wx * wy <= std::min(static_cast<double>(max_cells), kMostCells)) || !(clearance / cell <= kMostCells)) return {};
  const int nx = static_cast<int>(wx), ny = static_cast<int>(wy);
  const size_t cells = static_cast<size_t>(nx) * static_cast<size_t>(ny);
  auto cx = [&](double x) { return std::clamp(static_cast<int>((x - lo.x()) / cell), 0, nx - 1); };
  auto cy = [&](double y) { return std::clamp(static_cast<int>((y - lo.y()) / cell), 0, ny - 1); };
  auto at = [&](int i, int j) { return static_cast<size_t>(j) * nx + i; };
  const size_t no = outline.size();
  // The outline's points by cell (CSR) for the clearance; its segments by cell row for the inside test
  // along a horizontal ray (a segment can cross the ray's line only in its own rows).
  std::vector<int32_t> rim_offset(cells + 1, 0), rim_point(no);
  for (const auto& p : outline) ++rim_offset[at(cx(p.x()), cy(p.y())) + 1];
  for (size_t c = 0; c < cells; ++c) rim_offset[c + 1] += rim_offset[c];
  {
    std::vector<int32_t> next(rim_offset.begin(), rim_offset.end() - 1);
    for (size_t i = 0; i < no; ++i) rim_point[next[at(cx(outline[i].x()), cy(outline[i].y()))]++] = static_cast<int32_t>(i);
  }
  std::vector<std::vector<int32_t>> row_segments(ny);
  for (size_t i = 0; i < no; ++i) {
    const double ya = outline[i].y(), yb = outline[(i + 1) % no].y();
    for (int j = cy(std::min(ya, yb)); j <= cy(std::max(ya, yb)); ++j) row_segments[j].push_back(static_cast<int32_t>(i));
  }
  auto inside = [&](const Eigen::Vector2d& p) {
    bool in = false;
    for (int32_t i : row_segments[cy(p.y())]) {
      const Eigen::Vector2d& a = outline[i];
      const Eigen::Vector2d& b = outline[(i + 1) % no];
      if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < a.x() + (p.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x()))
        in = !in;
    }
    return in;
  };
  // Each cell outside, inside beyond every outline point's clearance (only other seeds to check), or
  // near the outline (everything to check).
  const int reach = static_cast<int>(std::min<double>(std::ceil(clearance / cell), std::max(nx, ny)));
  enum : uint8_t { kOutside, kClear, kNear };
  std::vector<uint8_t> kind(cells, kOutside);
  for (const auto& p : outline)
    for (int j = std::max(0, cy(p.y()) - reach - 1); j <= std::min(ny - 1, cy(p.y()) + reach + 1); ++j)
      for (int i = std::max(0, cx(p.x()) - reach - 1); i <= std::min(nx - 1, cx(p.x()) + reach + 1); ++i)
        kind[at(i, j)] = kNear;
  // The cells a segment crosses (and their neighbours), for an outline with points far apart.
  for (size_t k = 0; k < no; ++k) {
    const Eigen::Vector2d& a = outline[k];
    const Eigen::Vector2d& b = outline[(k + 1) % no];
    const int steps = static_cast<int>(std::min(4.0 * (nx + ny), 2.0 * (b - a).norm() / cell)) + 1;
    for (int t = 0; t <= steps; ++t) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(t) / steps);
      for (int j = std::max(0, cy(p.y()) - 1); j <= std::min(ny - 1, cy(p.y()) + 1); ++j)
        for (int i = std::max(0, cx(p.x()) - 1); i <= std::min(nx - 1, cx(p.x()) + 1); ++i) kind[at(i, j)] = kNear;
    }
  }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      if (kind[at(i, j)] != kNear && inside(lo + cell * Eigen::Vector2d(i + 0.5, j + 0.5))) kind[at(i, j)] = kClear;

  std::vector<Eigen::Vector2d> seeds;
  std::vector<int32_t> slot(cells, -1);
  auto fits = [&](const Eigen::Vector2d& p) {
    if (!(p.x() >= lo.x() && p.y() >= lo.y() && p.x() <= hi.x() && p.y() <= hi.y())) return false;
    const int i = cx(p.x()), j = cy(p.y());
    if (kind[at(i, j)] == kOutside || slot[at(i, j)] >= 0) return false;
    for (int b = std::max(0, j - 2); b <= std::min(ny - 1, j + 2); ++b)
      for (int a = std::max(0, i - 2); a <= std::min(nx - 1, i + 2); ++a)
        if (const int32_t q = slot[at(a, b)]; q >= 0 && (seeds[q] - p).squaredNorm() < r * r) return false;
    if (kind[at(i, j)] == kClear) return true;
    for (int b = std::max(0, j - reach); b <= std::min(ny - 1, j + reach); ++b)
      for (int a = std::max(0, i - reach); a <= std::min(nx - 1, i + reach); ++a)
        for (int32_t k = rim_offset[at(a, b)]; k < rim_offset[at(a, b) + 1]; ++k)
          if ((outline[rim_point[k]] - p).squaredNorm() < clearance * clearance) return false;
    return inside(p);
  };
  uint64_t state = 0x2545f4914f6cdd1dull;  // a fixed seed: the same points on every run
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  // The points darts are thrown around: every outline point (as -1 - i) first, so that each arm of the
  // region is reached, then each seed; one is dropped after kSeedTries misses.
  std::vector<int32_t> active(no);
  for (size_t i = 0; i < no; ++i) active[i] = -1 - static_cast<int32_t>(i);
  while (!active.empty()) {
    const size_t pick = std::min(active.size() - 1, static_cast<size_t>(uniform() * static_cast<double>(active.size())));
    const int32_t from = active[pick];
    const Eigen::Vector2d centre = from < 0 ? outline[static_cast<size_t>(-1 - from)] : seeds[from];
    const double inner = from < 0 ? clearance : r;
    bool placed = false;
    for (int t = 0; t < kSeedTries && !placed; ++t) {
      Eigen::Vector2d d;  // a direction, uniform: a point of the unit disc, by rejection
      double d2;
      do {
        d = Eigen::Vector2d(2.0 * uniform() - 1.0, 2.0 * uniform() - 1.0);
        d2 = d.squaredNorm();
      } while (d2 > 1.0 || d2 < 1e-4);
      const Eigen::Vector2d p = centre + (inner + r * uniform()) / std::sqrt(d2) * d;
      if (!fits(p)) continue;
      slot[at(cx(p.x()), cy(p.y()))] = static_cast<int32_t>(seeds.size());
      active.push_back(static_cast<int32_t>(seeds.size()));
      seeds.push_back(p);
      placed = true;
    }
    if (!placed) {
      active[pick] = active.back();
      active.pop_back();
    }
  }
  return seeds;
}

std::vector<Eigen::Vector2d> mesher_seeds(const std::vector<Eigen::Vector2d>& outline, double max_edge, size_t max_vertices) {
  if (outline.size() < 3 || !(max_edge > 0)) return {};
  const double expected = 2.0 * std::abs(signed_area(outline)) / (std::sqrt(3.0) * max_edge * max_edge);
  // A mesh over its budget (the mesher makes about 2.2 x this count) is refused by the refinement, as
  // without seeds; one over kSeededUpTo is not seeded, which bounds the grid's memory.
  if (!(expected > kSeededFrom) || expected > kSeededUpTo || 2.0 * expected > static_cast<double>(max_vertices)) return {};
  // The clearance keeps seeds out of the outline segments' diametral circles only for segments up to
  // sqrt(2) x 0.72 of the bound (an outline resampled at it): a longer one would be encroached and
  // split down to a seed's distance. Such an outline is refined from its points alone.
  const size_t n = outline.size();
  for (size_t i = 0; i < n; ++i)
    if (!((outline[(i + 1) % n] - outline[i]).norm() <= std::sqrt(2.0) * kSeedClearance * max_edge)) return {};
  return poisson_disk_fill(outline, kSeedSpacing * max_edge, kSeedClearance * max_edge,
                           static_cast<size_t>(32.0 * expected) + 4096);
}

PlanarMesh mesh_polygon(const std::vector<Eigen::Vector2d>& outline, double max_edge, size_t max_vertices) {
  if (outline.size() < 3) throw std::invalid_argument("mesh_polygon: fewer than three points");
  CDT cdt;
  std::vector<CDT::Vertex_handle> ring;
  ring.reserve(outline.size());
  for (const auto& p : outline) ring.push_back(cdt.insert(K::Point_2(p.x(), p.y())));
  for (size_t i = 0; i < ring.size(); ++i) {
    const auto a = ring[i], b = ring[(i + 1) % ring.size()];
    if (a != b) cdt.insert_constraint(a, b);
  }
  // CGAL's refinement inserts its points one at a time (a 90k-vertex patch: 0.95 s); well-spaced seeds
  // go in as one spatially sorted batch, and the refinement only fills their gaps (0.3 s in all).
  {
    const std::vector<Eigen::Vector2d> seeds = mesher_seeds(outline, max_edge, max_vertices);
    std::vector<K::Point_2> points;
    points.reserve(seeds.size());
    for (const auto& p : seeds) points.emplace_back(p.x(), p.y());
    cdt.insert(points.begin(), points.end());
  }
  // 0.125 bounds the shape (the smallest angle is about 20.7 degrees); max_edge bounds the edge length.
  // Refined step by step so that a region needing far more vertices than its area suggests (a sliver)
  // is refused instead of meshed for minutes.
  CGAL::Delaunay_mesher_2<CDT, Criteria> mesher(cdt, Criteria(0.125, max_edge));
  mesher.init();
  for (size_t steps = 0; !mesher.is_refinement_done(); ++steps) {
    mesher.step_by_step_refine_mesh();
    if (steps % 256 == 0 && cdt.number_of_vertices() > max_vertices)
      throw std::length_error("mesh_polygon: more than " + std::to_string(max_vertices) + " vertices");
  }

  PlanarMesh out;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) v->info() = -1;
  out.vertices.reserve(cdt.number_of_vertices());
  auto id_of = [&](CDT::Vertex_handle v) {
    if (v->info() < 0) {
      v->info() = static_cast<int32_t>(out.vertices.size());
      out.vertices.emplace_back(v->point().x(), v->point().y());
    }
    return v->info();
  };
  out.triangles.reserve(cdt.number_of_faces());
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    out.triangles.push_back({id_of(f->vertex(0)), id_of(f->vertex(1)), id_of(f->vertex(2))});
  }
  // Outline vertices: those on a constrained edge.
  std::vector<uint8_t> on_outline(out.vertices.size(), 0);
  for (const auto& e : cdt.constrained_edges())
    for (int k : {1, 2})
      if (const int32_t i = e.first->vertex((e.second + k) % 3)->info(); i >= 0) on_outline[i] = 1;
  split_outline_chords(out, on_outline);
  order_for_locality(out);
  return out;
}

void order_for_locality(PlanarMesh& m) {
  const size_t n = m.vertices.size();
  if (n == 0) return;
  Eigen::Vector2d lo = m.vertices[0], hi = m.vertices[0];
  for (const auto& p : m.vertices) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-300});
  // The point's cell on a 2^16 x 2^16 grid along a Hilbert curve: neighbours on the curve are
  // neighbours in the plane, so a face's corners lie close together in every per-vertex array.
  constexpr uint32_t side = 1u << 16;
  // A coordinate's cell; a non-finite one (never from the mesher, but this is a public function) to 0
  // instead of an undefined conversion.
  auto cell = [&](double t, double from) {
    const double c = (t - from) / span * (side - 1);
    return c > 0.0 ? (c < side - 1.0 ? static_cast<uint32_t>(c) : side - 1) : 0u;
  };
  auto hilbert = [&](const Eigen::Vector2d& p) {
    uint32_t x = cell(p.x(), lo.x()), y = cell(p.y(), lo.y());
    uint64_t d = 0;
    for (uint32_t s = side / 2; s > 0; s /= 2) {
      const uint32_t rx = (x & s) ? 1 : 0, ry = (y & s) ? 1 : 0;
      d += static_cast<uint64_t>(s) * s * ((3 * rx) ^ ry);
      if (ry == 0) {
        if (rx == 1) {
          x = side - 1 - x;
          y = side - 1 - y;
        }
        std::swap(x, y);
      }
    }
    return d;
  };
  std::vector<std::pair<uint64_t, int32_t>> keyed(n);
  for (size_t i = 0; i < n; ++i) keyed[i] = {hilbert(m.vertices[i]), static_cast<int32_t>(i)};
  std::sort(keyed.begin(), keyed.end());  // ties (one cell) by old index: the order is deterministic
  std::vector<int32_t> new_of(n);
  std::vector<Eigen::Vector2d> vertices(n);
  for (size_t i = 0; i < n; ++i) {
    new_of[keyed[i].second] = static_cast<int32_t>(i);
    vertices[i] = m.vertices[keyed[i].second];
  }
  m.vertices = std::move(vertices);
  for (auto& t : m.triangles)
    for (int32_t& v : t) v = new_of[v];
  // Faces by their smallest corner, which keeps each one's corners (rotated, not reflected) in place.
  std::stable_sort(m.triangles.begin(), m.triangles.end(), [](const auto& a, const auto& b) {
    return std::min({a[0], a[1], a[2]}) < std::min({b[0], b[1], b[2]});
  });
}

void split_outline_chords(PlanarMesh& m, std::vector<uint8_t>& on_outline) {
  // Only edges with both ends on the outline can be chords: the triangle of each such directed edge
  // (a few per outline vertex, where a map of all of a 200k mesh's edges took 0.2 s). A chord has a
  // triangle on both sides.
  auto key = [](int32_t u, int32_t v) { return (static_cast<uint64_t>(static_cast<uint32_t>(u)) << 32) | static_cast<uint32_t>(v); };
  std::unordered_map<uint64_t, int32_t> owner;
  for (int32_t t = 0; t < static_cast<int32_t>(m.triangles.size()); ++t)
    for (int k = 0; k < 3; ++k) {
      const int32_t u = m.triangles[t][k], v = m.triangles[t][(k + 1) % 3];
      if (on_outline[u] && on_outline[v]) owner[key(u, v)] = t;
    }
  std::vector<std::pair<int32_t, int32_t>> chords;
  for (const auto& [e, t] : owner) {
    const auto u = static_cast<int32_t>(e >> 32), v = static_cast<int32_t>(e & 0xffffffffu);
    if (u < v && owner.count(key(v, u))) chords.emplace_back(u, v);
  }
  std::sort(chords.begin(), chords.end());  // a fixed order, whatever the hash map's
  auto third = [&](int32_t t, int32_t u, int32_t v) {
    for (int32_t w : m.triangles[t])
      if (w != u && w != v) return w;
    return -1;
  };
  // A triangle's edge to another outline vertex moves with the part of the triangle that keeps it.
  auto moved = [&](int32_t u, int32_t v, int32_t t) {
    if (auto it = owner.find(key(u, v)); it != owner.end()) it->second = t;
  };
  for (const auto& [a, b] : chords) {
    const auto i0 = owner.find(key(a, b)), i1 = owner.find(key(b, a));
    if (i0 == owner.end() || i1 == owner.end()) continue;
    const int32_t t0 = i0->second, t1 = i1->second;
    const int32_t c = third(t0, a, b), d = third(t1, b, a);
    const int32_t mid = static_cast<int32_t>(m.vertices.size());
    m.vertices.push_back(0.5 * (m.vertices[a] + m.vertices[b]));
    on_outline.push_back(0);
    owner.erase(i0);
    owner.erase(key(b, a));
    m.triangles[t0] = {a, mid, c};  // keeps c -> a
    m.triangles[t1] = {b, mid, d};  // keeps d -> b
    m.triangles.push_back({mid, b, c});
    moved(b, c, static_cast<int32_t>(m.triangles.size()) - 1);
    m.triangles.push_back({mid, a, d});
    moved(a, d, static_cast<int32_t>(m.triangles.size()) - 1);
  }
}

}  // namespace plushie
