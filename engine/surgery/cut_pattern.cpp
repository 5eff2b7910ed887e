#include "engine/surgery/cut_pattern.hpp"

#include "engine/core/union_find.hpp"
#include "engine/geom/polyline.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace plushie {

namespace {

// One old patch cut: its kept vertices and triangles before they are split into connected pieces.
struct CutPiece {
  std::vector<Eigen::Vector2d> uv;
  std::vector<int32_t> v3, from;  // new 3D id, old pattern vertex (-1: a crossing)
  std::vector<std::array<int32_t, 3>> tris;
  std::vector<int32_t> tri_from;
  std::map<std::pair<int32_t, int32_t>, int32_t> crossing;  // old pattern edge (lo, hi) -> vertex
  std::vector<int32_t> old_to_new;                           // old pattern vertex -> vertex, or -1
};

}  // namespace

PatternCut cut_pattern(const Pattern& pattern, const std::vector<double>& sides) {
  const int32_t n3 = pattern.num_vertices3d();
  if (static_cast<int32_t>(sides.size()) != n3)
    throw std::invalid_argument("cut_pattern: " + std::to_string(sides.size()) + " sides for " + std::to_string(n3) +
                                " 3D vertices");
  for (double s : sides)
    if (!(std::isfinite(s) && s != 0.0)) throw std::invalid_argument("cut_pattern: a side that is zero or not finite");
  PatternCut out;
  // New 3D ids: the kept old vertices in their order, then one per crossed 3D edge, in the order met.
  std::vector<int32_t> kept3d(n3, -1);
  for (int32_t v = 0; v < n3; ++v)
    if (sides[v] > 0) {
      kept3d[v] = static_cast<int32_t>(out.vertex3d_from.size());
      out.vertex3d_from.push_back(v);
    }
  out.crossing_lo.assign(out.vertex3d_from.size(), -1);
  out.crossing_hi.assign(out.vertex3d_from.size(), -1);
  out.crossing_t.assign(out.vertex3d_from.size(), 0.0);
  std::map<std::pair<int32_t, int32_t>, int32_t> crossing3d;
  auto crossing_id = [&](int32_t a3, int32_t b3) {
    const auto key = std::minmax(a3, b3);
    auto it = crossing3d.find(key);
    if (it != crossing3d.end()) return it->second;
    const int32_t id = static_cast<int32_t>(out.vertex3d_from.size());
    out.vertex3d_from.push_back(-1);
    out.crossing_lo.push_back(key.first);
    out.crossing_hi.push_back(key.second);
    out.crossing_t.push_back(sides[key.first] / (sides[key.first] - sides[key.second]));
    crossing3d.emplace(key, id);
    return id;
  };

  // Each patch's kept part, its crossed triangles split along the cut.
  std::vector<CutPiece> pieces(pattern.patches.size());
  for (size_t pi = 0; pi < pattern.patches.size(); ++pi) {
    const Patch& patch = pattern.patches[pi];
    CutPiece& piece = pieces[pi];
    const std::vector<Eigen::Vector2d> uv = patch.all_uv();
    const int32_t nv = patch.num_vertices();
    std::vector<int32_t> v3(nv);
    for (int32_t i = 0; i < nv; ++i) v3[i] = patch.vertex3d(i);
    piece.old_to_new.assign(nv, -1);
    auto kept_vertex = [&](int32_t i) {
      if (piece.old_to_new[i] < 0) {
        piece.old_to_new[i] = static_cast<int32_t>(piece.uv.size());
        piece.uv.push_back(uv[i]);
        piece.v3.push_back(kept3d[v3[i]]);
        piece.from.push_back(i);
      }
      return piece.old_to_new[i];
    };
    auto crossing_vertex = [&](int32_t i, int32_t j) {
      const auto key = std::minmax(i, j);
      auto it = piece.crossing.find(key);
      if (it != piece.crossing.end()) return it->second;
      const int32_t id3 = crossing_id(v3[i], v3[j]);
      // t runs from the lower 3D id to the higher: the same point for every pattern edge on that 3D edge.
      const double t = out.crossing_t[id3];
      const bool i_low = v3[i] == out.crossing_lo[id3];
      const Eigen::Vector2d p = i_low ? Eigen::Vector2d((1 - t) * uv[i] + t * uv[j]) : Eigen::Vector2d((1 - t) * uv[j] + t * uv[i]);
      const int32_t k = static_cast<int32_t>(piece.uv.size());
      piece.uv.push_back(p);
      piece.v3.push_back(id3);
      piece.from.push_back(-1);
      piece.crossing.emplace(key, k);
      return k;
    };
    const auto tris = patch.triangles();
    for (size_t ti = 0; ti < tris.size(); ++ti) {
      const auto& t = tris[ti];
      const bool in[3] = {sides[v3[t[0]]] > 0, sides[v3[t[1]]] > 0, sides[v3[t[2]]] > 0};
      const int kept = in[0] + in[1] + in[2];
      auto emit = [&](int32_t a, int32_t b, int32_t c) {
        piece.tris.push_back({a, b, c});
        piece.tri_from.push_back(static_cast<int32_t>(ti));
      };
      if (kept == 0) continue;
      if (kept == 3) {
        emit(kept_vertex(t[0]), kept_vertex(t[1]), kept_vertex(t[2]));
        continue;
      }
      // Rotate so that corner r is the one alone on its side; the order stays counter-clockwise.
      int r = 0;
      for (int k = 0; k < 3; ++k)
        if ((kept == 1) == in[k]) r = k;
      const int32_t a = t[r], b = t[(r + 1) % 3], c = t[(r + 2) % 3];
      if (kept == 1) {  // a kept alone: the corner triangle
        emit(kept_vertex(a), crossing_vertex(a, b), crossing_vertex(c, a));
      } else {  // a removed alone: the quad b, c, x_ca, x_ab, split along its shorter diagonal
        const int32_t vb = kept_vertex(b), vc = kept_vertex(c), xca = crossing_vertex(c, a), xab = crossing_vertex(a, b);
        if ((piece.uv[vb] - piece.uv[xca]).squaredNorm() <= (piece.uv[vc] - piece.uv[xab]).squaredNorm()) {
          emit(vb, vc, xca);
          emit(vb, xca, xab);
        } else {
          emit(vb, vc, xab);
          emit(vc, xca, xab);
        }
      }
    }
  }

  // Each piece into its connected parts: the largest by area keeps the patch's id.
  using Place = std::pair<int32_t, int32_t>;  // (new patch index, vertex)
  std::map<std::pair<int32_t, int32_t>, Place> where;                   // (old patch id, old vertex)
  std::map<std::tuple<int32_t, int32_t, int32_t>, Place> where_crossing;  // (old patch id, old edge lo, hi)
  int32_t next_patch_id = pattern.next_patch_id;
  for (size_t pi = 0; pi < pieces.size(); ++pi) {
    const CutPiece& piece = pieces[pi];
    if (piece.tris.empty()) continue;
    const Patch& old = pattern.patches[pi];
    UnionFind uf(piece.uv.size());
    for (const auto& t : piece.tris) {
      uf.join(t[0], t[1]);
      uf.join(t[1], t[2]);
    }
    // The parts in the order of their first triangle, then the largest by area first (stable: equal
    // areas keep that order).
    std::vector<int32_t> roots;
    std::map<int32_t, double> area_of;
    for (const auto& t : piece.tris) {
      const int32_t root = uf.find(t[0]);
      if (!area_of.count(root)) roots.push_back(root);
      area_of[root] += triangle_area(piece.uv[t[0]], piece.uv[t[1]], piece.uv[t[2]]);
    }
    std::stable_sort(roots.begin(), roots.end(), [&](int32_t x, int32_t y) { return area_of[x] > area_of[y]; });
    for (size_t k = 0; k < roots.size(); ++k) {
      const int32_t root = roots[k];
      const int32_t new_index = static_cast<int32_t>(out.pattern.patches.size());
      std::vector<int32_t> local(piece.uv.size(), -1);
      std::vector<Eigen::Vector2d> uv;
      std::vector<int32_t> v3;
      PatchMap map;
      map.old_id = old.id;
      std::vector<std::array<int32_t, 3>> tris;
      for (size_t ti = 0; ti < piece.tris.size(); ++ti) {
        const auto& t = piece.tris[ti];
        if (uf.find(t[0]) != root) continue;
        std::array<int32_t, 3> nt{};
        for (int c = 0; c < 3; ++c) {
          if (local[t[c]] < 0) {
            local[t[c]] = static_cast<int32_t>(uv.size());
            uv.push_back(piece.uv[t[c]]);
            v3.push_back(piece.v3[t[c]]);
            map.vertex_from.push_back(piece.from[t[c]]);
          }
          nt[c] = local[t[c]];
        }
        tris.push_back(nt);
        map.triangle_from.push_back(piece.tri_from[ti]);
      }
      const int32_t id = k == 0 ? old.id : next_patch_id++;
      Patch made = Patch::from_triangles(id, k == 0 ? old.name : old.name + "-" + std::to_string(k + 1), uv, tris, v3);
      made.part = old.part;
      // The cut's open edges: boundary edges between two crossings.
      std::vector<std::array<int32_t, 2>> open;
      for (const auto& loop : made.boundary_loops())
        for (size_t i = 0; i < loop.size(); ++i) {
          const int32_t a = loop[i], b = loop[(i + 1) % loop.size()];
          if (map.vertex_from[a] < 0 && map.vertex_from[b] < 0) open.push_back({a, b});
        }
      out.open_edges.push_back(std::move(open));
      out.pattern.patches.push_back(std::move(made));
      out.patches.push_back(std::move(map));
      for (size_t i = 0; i < piece.uv.size(); ++i)
        if (local[i] >= 0 && piece.from[i] >= 0) where[{old.id, piece.from[i]}] = {new_index, local[i]};
      for (const auto& [key, vi] : piece.crossing)
        if (local[vi] >= 0) where_crossing[{old.id, key.first, key.second}] = {new_index, local[vi]};
    }
  }
  out.pattern.next_patch_id = next_patch_id;

  // Each seam's surviving runs: kept vertices, a run ended by the crossing of the edge where it leaves
  // the kept side (and begun by the one where it comes back). Both sides sew the same 3D vertices, so
  // their runs match point by point.
  out.pattern.next_seam_id = pattern.next_seam_id;
  for (const Seam& seam : pattern.seams) {
    const SeamSide& s0 = seam.sides[0];
    const SeamSide& s1 = seam.sides[1];
    const Patch& p0 = pattern.patch(s0.patch);
    const size_t m = s0.vertices.size();
    auto kept = [&](size_t i) { return sides[p0.vertex3d(s0.vertices[i])] > 0; };
    std::vector<std::array<Place, 2>> run;
    bool first_run = true;
    auto flush = [&] {
      if (run.size() >= 2 && run.front()[0].first == run.back()[0].first && run.front()[1].first == run.back()[1].first) {
        Seam made;
        made.id = first_run ? seam.id : out.pattern.next_seam_id++;
        made.kind = seam.kind;
        made.sides[0].patch = out.pattern.patches[run.front()[0].first].id;
        made.sides[1].patch = out.pattern.patches[run.front()[1].first].id;
        for (const auto& pair : run) {
          made.sides[0].vertices.push_back(pair[0].second);
          made.sides[1].vertices.push_back(pair[1].second);
        }
        out.pattern.seams.push_back(std::move(made));
        out.seam_from.push_back(seam.id);
        first_run = false;
      }
      run.clear();
    };
    auto crossing_place = [&](const SeamSide& side, size_t i, size_t j) {
      const auto key = std::minmax(side.vertices[i], side.vertices[j]);
      return where_crossing.at({side.patch, key.first, key.second});
    };
    for (size_t i = 0; i < m; ++i) {
      if (kept(i)) {
        if (i > 0 && !kept(i - 1)) run.push_back({crossing_place(s0, i - 1, i), crossing_place(s1, i - 1, i)});
        run.push_back({where.at({s0.patch, s0.vertices[i]}), where.at({s1.patch, s1.vertices[i]})});
        if (i + 1 < m && !kept(i + 1)) {
          run.push_back({crossing_place(s0, i, i + 1), crossing_place(s1, i, i + 1)});
          flush();
        }
      }
    }
    flush();
  }
  return out;
}

std::vector<Eigen::Vector3d> carried_positions(const PatternCut& cut, const Model& old) {
  std::vector<Eigen::Vector3d> p(cut.vertex3d_from.size());
  for (size_t v = 0; v < p.size(); ++v) {
    if (cut.vertex3d_from[v] >= 0) {
      p[v] = old.world(cut.vertex3d_from[v]);
    } else {
      const double t = cut.crossing_t[v];
      p[v] = (1.0 - t) * old.world(cut.crossing_lo[v]) + t * old.world(cut.crossing_hi[v]);
    }
  }
  return p;
}

}  // namespace plushie
