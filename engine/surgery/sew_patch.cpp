#include "engine/surgery/sew_patch.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_set>
#include <utility>

namespace plushie {

namespace {

uint64_t pair_key(int32_t a, int32_t b) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

// A patch's boundary edges, directed as its triangles run them (the inside on the left): OpenMesh's
// boundary halfedges reversed. Per boundary edge (from, to) the triangle it belongs to.
std::unordered_map<uint64_t, int32_t> boundary_halfedges(const Patch& patch) {
  const PatchMesh& mesh = patch.mesh();
  std::unordered_map<uint64_t, int32_t> out;
  for (auto h : mesh.halfedges()) {
    if (!mesh.is_boundary(h)) continue;
    const auto inner = mesh.opposite_halfedge_handle(h);
    const int32_t from = mesh.from_vertex_handle(inner).idx(), to = mesh.to_vertex_handle(inner).idx();
    out.emplace(pair_key(from, to), mesh.face_handle(inner).idx());
  }
  return out;
}

// Where a pattern edge (patch index, unordered vertex pair) is sewn: the seam and the side.
using SewnAt = std::map<std::tuple<int32_t, int32_t, int32_t>, std::pair<int32_t, int>>;

SewnAt sewn_edges(const Pattern& pattern) {
  std::map<int32_t, int32_t> index_of;
  for (size_t i = 0; i < pattern.patches.size(); ++i) index_of[pattern.patches[i].id] = static_cast<int32_t>(i);
  SewnAt out;
  for (size_t s = 0; s < pattern.seams.size(); ++s)
    for (int side = 0; side < 2; ++side) {
      const SeamSide& ss = pattern.seams[s].sides[side];
      const auto it = index_of.find(ss.patch);
      if (it == index_of.end()) continue;
      for (size_t i = 0; i + 1 < ss.vertices.size(); ++i) {
        const auto [lo, hi] = std::minmax(ss.vertices[i], ss.vertices[i + 1]);
        out[{it->second, lo, hi}] = {static_cast<int32_t>(s), side};
      }
    }
  return out;
}

struct FlatPatch {
  std::vector<Eigen::Vector2d> uv;
  std::vector<int32_t> v3;
  std::vector<std::array<int32_t, 3>> tris;
  std::vector<int32_t> tri_from;
  std::unordered_map<uint64_t, int32_t> boundary;  // (from, to) -> triangle
};

}  // namespace

BoundaryEdges::BoundaryEdges(const Pattern& pattern) {
  const SewnAt sewn = sewn_edges(pattern);
  for (size_t pi = 0; pi < pattern.patches.size(); ++pi) {
    const Patch& p = pattern.patches[pi];
    for (const auto& [k, t] : boundary_halfedges(p)) {
      const int32_t from = static_cast<int32_t>(k >> 32), to = static_cast<int32_t>(k & 0xffffffffu);
      const auto [lo, hi] = std::minmax(from, to);
      Edge e{static_cast<int32_t>(pi), from, to, sewn.count({static_cast<int32_t>(pi), lo, hi}) > 0};
      edges_[key(p.vertex3d(from), p.vertex3d(to))] = e;
    }
  }
}

const BoundaryEdges::Edge* BoundaryEdges::find(int32_t a, int32_t b) const {
  const auto it = edges_.find(key(a, b));
  return it == edges_.end() ? nullptr : &it->second;
}

SplitEdges split_boundary_edges(Pattern pattern, const std::vector<EdgeSplit>& splits) {
  const BoundaryEdges edges(pattern);
  const SewnAt sewn = sewn_edges(pattern);
  SplitEdges out;
  std::vector<FlatPatch> flat(pattern.patches.size());
  std::vector<uint8_t> touched(pattern.patches.size(), 0);
  auto flat_of = [&](int32_t pi) -> FlatPatch& {
    FlatPatch& f = flat[pi];
    if (!touched[pi]) {
      const Patch& p = pattern.patches[pi];
      f.uv = p.all_uv();
      for (int32_t i = 0; i < p.num_vertices(); ++i) f.v3.push_back(p.vertex3d(i));
      f.tris = p.triangles();
      f.tri_from.resize(f.tris.size());
      for (size_t t = 0; t < f.tris.size(); ++t) f.tri_from[t] = static_cast<int32_t>(t);
      f.boundary = boundary_halfedges(p);
      touched[pi] = 1;
    }
    return f;
  };
  // Splits the patch's boundary edge (from, to) at the fractions, the new vertices' 3D ids given; returns
  // their pattern vertices in order from `from`.
  auto split_one = [&](int32_t pi, int32_t from, int32_t to, const std::vector<double>& at,
                       const std::vector<int32_t>& ids) {
    FlatPatch& f = flat_of(pi);
    const auto it = f.boundary.find(pair_key(from, to));
    if (it == f.boundary.end()) throw std::logic_error("split_boundary_edges: a boundary edge has no triangle");
    const int32_t t = it->second;
    f.boundary.erase(it);
    const auto tri = f.tris[t];
    int c = 0;
    while (!(tri[c] == from && tri[(c + 1) % 3] == to)) ++c;
    const int32_t o = tri[(c + 2) % 3];
    std::vector<int32_t> chain{from};
    for (size_t k = 0; k < at.size(); ++k) {
      chain.push_back(static_cast<int32_t>(f.uv.size()));
      f.uv.push_back((1.0 - at[k]) * f.uv[from] + at[k] * f.uv[to]);
      f.v3.push_back(ids[k]);
    }
    chain.push_back(to);
    for (size_t k = 0; k + 1 < chain.size(); ++k) {
      const int32_t idx = k == 0 ? t : static_cast<int32_t>(f.tris.size());
      const std::array<int32_t, 3> fan{chain[k], chain[k + 1], o};
      if (k == 0) f.tris[t] = fan;
      else {
        f.tris.push_back(fan);
        f.tri_from.push_back(f.tri_from[t]);
      }
      f.boundary[pair_key(chain[k], chain[k + 1])] = idx;
      if (k + 2 == chain.size()) {
        const auto other = f.boundary.find(pair_key(to, o));  // the old triangle's next edge, now this fan's
        if (other != f.boundary.end()) other->second = idx;
      }
    }
    return std::vector<int32_t>(chain.begin() + 1, chain.end() - 1);
  };
  // Inserts the 3D ids' pattern vertices into a seam side between its consecutive vertices u and w.
  auto insert_in_side = [&](SeamSide& side, int32_t u, int32_t w, const std::vector<int32_t>& from_u) {
    for (size_t i = 0; i + 1 < side.vertices.size(); ++i) {
      if (side.vertices[i] == u && side.vertices[i + 1] == w) {
        side.vertices.insert(side.vertices.begin() + static_cast<std::ptrdiff_t>(i) + 1, from_u.begin(), from_u.end());
        return;
      }
      if (side.vertices[i] == w && side.vertices[i + 1] == u) {
        side.vertices.insert(side.vertices.begin() + static_cast<std::ptrdiff_t>(i) + 1, from_u.rbegin(), from_u.rend());
        return;
      }
    }
    throw std::logic_error("split_boundary_edges: a sewn edge is not on its seam side");
  };

  int32_t next3 = pattern.num_vertices3d();
  std::unordered_set<uint64_t> done;
  for (const EdgeSplit& s : splits) {
    const BoundaryEdges::Edge* e = edges.find(s.a, s.b);
    if (!e)
      throw std::invalid_argument("split_boundary_edges: (" + std::to_string(s.a) + ", " + std::to_string(s.b) +
                                  ") is no boundary edge of the pattern");
    for (size_t k = 0; k < s.at.size(); ++k)
      if (!(s.at[k] > 0.0 && s.at[k] < 1.0) || (k > 0 && !(s.at[k] > s.at[k - 1])))
        throw std::invalid_argument("split_boundary_edges: the fractions on an edge are not ascending within (0, 1)");
    if (!done.insert(pair_key(std::min(s.a, s.b), std::max(s.a, s.b))).second)
      throw std::invalid_argument("split_boundary_edges: an edge is split twice");
    if (s.at.empty()) continue;
    std::vector<int32_t> ids;
    for (double t : s.at) {
      ids.push_back(next3++);
      out.edge_a.push_back(s.a);
      out.edge_b.push_back(s.b);
      out.edge_t.push_back(t);
    }
    const std::vector<int32_t> added = split_one(e->patch, e->from, e->to, s.at, ids);
    if (!e->sewn) continue;
    const auto [lo, hi] = std::minmax(e->from, e->to);
    const auto [seam_index, side] = sewn.at({e->patch, lo, hi});
    Seam& seam = pattern.seams[seam_index];
    SeamSide& mine = seam.sides[side];
    SeamSide& theirs = seam.sides[1 - side];
    // The partner edge: the other side's vertices at the same places, running b to a.
    size_t pair_at = mine.vertices.size();
    for (size_t i = 0; i + 1 < mine.vertices.size() && pair_at == mine.vertices.size(); ++i)
      if ((mine.vertices[i] == e->from && mine.vertices[i + 1] == e->to) ||
          (mine.vertices[i] == e->to && mine.vertices[i + 1] == e->from))
        pair_at = i;
    if (pair_at == mine.vertices.size()) throw std::logic_error("split_boundary_edges: a sewn edge is not on its seam side");
    const size_t at_from = mine.vertices[pair_at] == e->from ? pair_at : pair_at + 1;
    const size_t at_to = at_from == pair_at ? pair_at + 1 : pair_at;
    const int32_t partner_from = theirs.vertices[at_from], partner_to = theirs.vertices[at_to];
    int32_t partner_patch = -1;
    for (size_t i = 0; i < pattern.patches.size(); ++i)
      if (pattern.patches[i].id == theirs.patch) partner_patch = static_cast<int32_t>(i);
    std::vector<double> back(s.at.rbegin(), s.at.rend());
    for (double& t : back) t = 1.0 - t;
    const std::vector<int32_t> partner_ids(ids.rbegin(), ids.rend());
    const std::vector<int32_t> partner_added = split_one(partner_patch, partner_to, partner_from, back, partner_ids);
    insert_in_side(mine, e->from, e->to, added);
    insert_in_side(theirs, partner_to, partner_from, partner_added);
  }
  // The touched patches rebuilt from their arrays; the rest are moved on as they are.
  for (size_t pi = 0; pi < pattern.patches.size(); ++pi) {
    Patch& old = pattern.patches[pi];
    PatchMap map;
    map.old_id = old.id;
    if (!touched[pi]) {
      map.vertex_from.resize(old.num_vertices());
      for (int32_t i = 0; i < old.num_vertices(); ++i) map.vertex_from[i] = i;
      map.triangle_from.resize(old.num_triangles());
      for (int32_t t = 0; t < old.num_triangles(); ++t) map.triangle_from[t] = t;
    } else {
      const FlatPatch& f = flat[pi];
      map.vertex_from.assign(f.uv.size(), -1);
      for (int32_t i = 0; i < old.num_vertices(); ++i) map.vertex_from[i] = i;
      map.triangle_from = f.tri_from;
      Patch p = Patch::from_triangles(old.id, old.name, f.uv, f.tris, f.v3);
      p.part = old.part;
      old = std::move(p);
    }
    out.patches.push_back(std::move(map));
  }
  out.pattern = std::move(pattern);
  return out;
}

SewnPatch sew_patch(Pattern pattern, Patch patch) {
  for (const Patch& p : pattern.patches)
    if (p.id == patch.id) throw std::invalid_argument("sew_patch: patch id " + std::to_string(patch.id) + " is taken");
  const BoundaryEdges edges(pattern);
  const int32_t n3 = pattern.num_vertices3d();
  const auto boundary = boundary_halfedges(patch);
  std::unordered_map<int32_t, int32_t> next;  // along the new patch's outline
  for (const auto& [k, t] : boundary) {
    const int32_t from = static_cast<int32_t>(k >> 32), to = static_cast<int32_t>(k & 0xffffffffu);
    if (!next.emplace(from, to).second) throw std::invalid_argument("sew_patch: the patch's outline touches itself");
  }
  SewnPatch out;
  std::vector<uint8_t> on_outline(patch.num_vertices(), 0);
  for (const auto& [from, to] : next) on_outline[from] = 1;
  std::vector<uint8_t> fresh(patch.num_vertices(), 0);  // a new 3D vertex
  for (int32_t i = 0; i < patch.num_vertices(); ++i) {
    const int32_t v3 = patch.vertex3d(i);
    if (v3 >= n3 || (v3 >= 0 && !on_outline[i]))
      throw std::invalid_argument(on_outline[i] ? "sew_patch: an outline vertex is sewn to no 3D vertex of the pattern"
                                                : "sew_patch: an inner vertex is given a 3D vertex");
    if (v3 < 0) {
      fresh[i] = 1;
      patch.set_vertex3d(i, n3 + static_cast<int32_t>(out.new_vertices.size()));
      out.new_vertices.push_back(i);
    }
  }
  // Each outline loop in order, each edge's partner on the pattern.
  std::vector<uint8_t> visited(patch.num_vertices(), 0);
  std::vector<int32_t> starts;
  for (const auto& [from, to] : next) starts.push_back(from);
  std::sort(starts.begin(), starts.end());
  std::unordered_set<uint64_t> claimed;
  std::vector<Seam> seams;
  int32_t next_seam = pattern.next_seam_id;
  for (int32_t start : starts) {
    if (visited[start]) continue;
    std::vector<int32_t> loop;
    for (int32_t v = start; !visited[v]; v = next.at(v)) {
      visited[v] = 1;
      loop.push_back(v);
    }
    const size_t m = loop.size();
    std::vector<const BoundaryEdges::Edge*> partner(m);
    for (size_t k = 0; k < m; ++k) {
      if (fresh[loop[k]] || fresh[loop[(k + 1) % m]]) continue;  // left open: a later patch sews onto it
      const int32_t a = patch.vertex3d(loop[k]), b = patch.vertex3d(loop[(k + 1) % m]);
      partner[k] = edges.find(b, a);
      if (!partner[k] || partner[k]->sewn)
        throw std::invalid_argument("sew_patch: the outline edge (" + std::to_string(a) + ", " + std::to_string(b) +
                                    ") meets no open boundary edge of the pattern");
      if (!claimed.insert(pair_key(b, a)).second)
        throw std::invalid_argument("sew_patch: two outline edges are sewn to one boundary edge");
    }
    // Runs: consecutive edges along one patch whose partners meet at one pattern vertex.
    auto joins = [&](size_t k) {  // edge k - 1 and edge k continue one run
      const auto* p = partner[(k + m - 1) % m];
      const auto* q = partner[k];
      return p && q && p->patch == q->patch && p->from == q->to;
    };
    size_t first = 0;
    while (first < m && joins(first)) ++first;
    std::vector<std::pair<size_t, size_t>> runs;  // edges [begin, end) counted from `first`, mod m
    if (first == m) {
      runs = {{0, m / 2}, {m / 2, m}};
      first = 0;
    } else {
      for (size_t j = 0; j < m;) {
        if (!partner[(first + j) % m]) {
          ++j;
          continue;
        }
        size_t end = j + 1;
        while (end < m && joins((first + end) % m)) ++end;
        runs.push_back({j, end});
        j = end;
      }
    }
    for (const auto& [begin, end] : runs) {
      Seam seam;
      seam.id = next_seam++;
      seam.sides[0].patch = patch.id;
      seam.sides[1].patch = pattern.patches[partner[(first + begin) % m]->patch].id;
      for (size_t j = begin; j <= end; ++j) {
        const size_t k = (first + j) % m;
        seam.sides[0].vertices.push_back(loop[k]);
        // Outline vertex k starts edge k (its partner ends there) and ends edge k - 1.
        seam.sides[1].vertices.push_back(j < end ? partner[k]->to : partner[(k + m - 1) % m]->from);
      }
      out.seams.push_back(seam.id);
      seams.push_back(std::move(seam));
    }
  }
  out.pattern = std::move(pattern);
  for (Seam& seam : seams) out.pattern.seams.push_back(std::move(seam));
  out.pattern.next_seam_id = next_seam;
  out.pattern.next_patch_id = std::max(out.pattern.next_patch_id, patch.id + 1);
  out.pattern.patches.push_back(std::move(patch));
  return out;
}

}  // namespace plushie
