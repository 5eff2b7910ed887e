#include "engine/geom/mesher.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace plushie {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
}  // namespace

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
  std::unordered_map<CDT::Vertex_handle, int32_t> index;
  auto id_of = [&](CDT::Vertex_handle v) {
    auto [it, fresh] = index.try_emplace(v, static_cast<int32_t>(out.vertices.size()));
    if (fresh) out.vertices.emplace_back(v->point().x(), v->point().y());
    return it->second;
  };
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    out.triangles.push_back({id_of(f->vertex(0)), id_of(f->vertex(1)), id_of(f->vertex(2))});
  }
  // Outline vertices: those on a constrained edge.
  std::vector<uint8_t> on_outline(out.vertices.size(), 0);
  for (auto e = cdt.finite_edges_begin(); e != cdt.finite_edges_end(); ++e) {
    if (!cdt.is_constrained(*e)) continue;
    for (int k : {1, 2}) {
      auto it = index.find(e->first->vertex((e->second + k) % 3));
      if (it != index.end()) on_outline[it->second] = 1;
    }
  }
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
