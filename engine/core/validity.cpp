// The invariants every pattern and model keeps between operations (pattern.hpp, model.hpp), checked in
// the spirit of geometry-central's validateConnectivity(): the runner calls Model::validity_problem()
// after every construct and fit in debug and sanitizer builds, and the tests call it on every result.
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/core/union_find.hpp"

namespace plushie {

namespace {

std::string patch_name(const Patch& p) { return "patch " + std::to_string(p.id) + " (" + p.name + ")"; }

// A key for an undirected pattern edge of one patch.
std::pair<int32_t, int32_t> edge_key(int32_t a, int32_t b) { return a < b ? std::pair{a, b} : std::pair{b, a}; }

// Union-find over the pattern's vertices (all patches, one index space), joined where seams sew them.
struct Classes : UnionFind {
  using UnionFind::UnionFind;
  int32_t root(int32_t i) { return find(i); }
};

// Whether face f runs from a to b (b follows a in its counter-clockwise order).
bool runs(const std::array<int32_t, 3>& t, int32_t a, int32_t b) {
  for (int k = 0; k < 3; ++k)
    if (t[k] == a) return t[(k + 1) % 3] == b;
  return false;
}

}  // namespace

std::string Pattern::validity_problem() const {
  std::set<int32_t> patch_ids, seam_ids;
  int32_t n3 = 0;
  for (const Patch& p : patches) {
    if (p.id < 0 || p.id >= next_patch_id)
      return patch_name(p) + ": its id is outside [0, next_patch_id = " + std::to_string(next_patch_id) + ")";
    if (!patch_ids.insert(p.id).second) return patch_name(p) + ": two patches have this id";
    if (p.num_triangles() == 0) return patch_name(p) + ": it has no triangles";
    for (int32_t i = 0; i < p.num_vertices(); ++i) {
      if (p.vertex3d(i) < 0) return patch_name(p) + ": vertex " + std::to_string(i) + " maps to no 3D vertex";
      n3 = std::max(n3, p.vertex3d(i) + 1);
    }
  }
  std::set<int32_t> with_dart;
  for (const Seam& s : seams)
    if (s.kind == SeamKind::Dart) with_dart.insert(s.sides[0].patch);
  for (const Patch& p : patches)
    if (const std::string why = p.validity_problem(with_dart.count(p.id) > 0); !why.empty()) return patch_name(p) + ": " + why;
  // 3D ids are contiguous, and a 3D vertex that several pattern vertices share is sewn: all of them lie
  // on a boundary (an interior pattern vertex is its 3D vertex's only source).
  std::vector<int32_t> sources(n3, 0);
  std::vector<uint8_t> interior_source(n3, 0);
  for (const Patch& p : patches) {
    const std::vector<uint8_t> on_boundary = p.boundary_flags();
    for (int32_t i = 0; i < p.num_vertices(); ++i) {
      ++sources[p.vertex3d(i)];
      if (!on_boundary[i]) interior_source[p.vertex3d(i)] = 1;
    }
  }
  for (int32_t v = 0; v < n3; ++v) {
    if (sources[v] == 0) return "3D vertex " + std::to_string(v) + " has no pattern vertex: 3D ids are not contiguous";
    if (sources[v] > 1 && interior_source[v])
      return "3D vertex " + std::to_string(v) + " is shared by " + std::to_string(sources[v]) +
             " pattern vertices, one of them inside its patch";
  }
  // Every seam side runs along its patch's boundary, the two sides sew the same 3D vertices point by
  // point, and every boundary edge of every patch is sewn exactly once (the toy is closed).
  std::vector<std::set<std::pair<int32_t, int32_t>>> sewn(patches.size());
  auto index_of = [&](int32_t id) -> int32_t {
    for (size_t k = 0; k < patches.size(); ++k)
      if (patches[k].id == id) return static_cast<int32_t>(k);
    return -1;
  };
  for (const Seam& s : seams) {
    const std::string name = "seam " + std::to_string(s.id);
    if (s.id < 0 || s.id >= next_seam_id)
      return name + ": its id is outside [0, next_seam_id = " + std::to_string(next_seam_id) + ")";
    if (!seam_ids.insert(s.id).second) return name + ": two seams have this id";
    const bool one_patch = s.sides[0].patch == s.sides[1].patch;
    if (one_patch != (s.kind == SeamKind::Dart))
      return name + (one_patch ? ": both sides lie on one patch but it is not a dart" : ": a dart whose sides lie on two patches");
    if (s.sides[0].vertices.size() != s.sides[1].vertices.size())
      return name + ": its sides have " + std::to_string(s.sides[0].vertices.size()) + " and " +
             std::to_string(s.sides[1].vertices.size()) + " vertices";
    if (s.sides[0].vertices.size() < 2) return name + ": a side has fewer than two vertices";
    for (int side = 0; side < 2; ++side) {
      const int32_t k = index_of(s.sides[side].patch);
      if (k < 0) return name + ": side " + std::to_string(side) + " names patch " + std::to_string(s.sides[side].patch) + ", which does not exist";
      const Patch& p = patches[k];
      const auto& mesh = p.mesh();
      const auto& vs = s.sides[side].vertices;
      for (int32_t v : vs)
        if (v < 0 || v >= p.num_vertices())
          return name + ": side " + std::to_string(side) + " names vertex " + std::to_string(v) + " of " + patch_name(p) + ", which has " + std::to_string(p.num_vertices());
      for (size_t i = 0; i + 1 < vs.size(); ++i) {
        const auto h = mesh.find_halfedge(PatchMesh::VertexHandle(vs[i]), PatchMesh::VertexHandle(vs[i + 1]));
        if (!h.is_valid() || !mesh.is_boundary(mesh.edge_handle(h)))
          return name + ": side " + std::to_string(side) + " steps from vertex " + std::to_string(vs[i]) + " to " +
                 std::to_string(vs[i + 1]) + " of " + patch_name(p) + " off the boundary";
        if (!sewn[k].insert(edge_key(vs[i], vs[i + 1])).second)
          return name + ": the boundary edge " + std::to_string(vs[i]) + "-" + std::to_string(vs[i + 1]) + " of " +
                 patch_name(p) + " is sewn twice";
      }
    }
    const Patch& p0 = patches[index_of(s.sides[0].patch)];
    const Patch& p1 = patches[index_of(s.sides[1].patch)];
    for (size_t i = 0; i < s.sides[0].vertices.size(); ++i)
      if (p0.vertex3d(s.sides[0].vertices[i]) != p1.vertex3d(s.sides[1].vertices[i]))
        return name + ": point " + std::to_string(i) + " of its sides is not one 3D vertex";
  }
  for (size_t k = 0; k < patches.size(); ++k) {
    const auto& mesh = patches[k].mesh();
    for (const auto e : mesh.edges()) {
      if (!mesh.is_boundary(e)) continue;
      const auto h = mesh.halfedge_handle(e, 0);
      const int32_t a = mesh.from_vertex_handle(h).idx(), b = mesh.to_vertex_handle(h).idx();
      if (!sewn[k].count(edge_key(a, b)))
        return patch_name(patches[k]) + ": its boundary edge " + std::to_string(a) + "-" + std::to_string(b) + " is sewn to nothing";
    }
  }
  // Pattern vertices share a 3D vertex only where seams sew them together (directly or through others).
  std::vector<int32_t> base(patches.size() + 1, 0);
  for (size_t k = 0; k < patches.size(); ++k) base[k + 1] = base[k] + patches[k].num_vertices();
  Classes classes(static_cast<size_t>(base.back()));
  for (const Seam& s : seams) {
    const int32_t k0 = index_of(s.sides[0].patch), k1 = index_of(s.sides[1].patch);
    for (size_t i = 0; i < s.sides[0].vertices.size(); ++i)
      classes.join(base[k0] + s.sides[0].vertices[i], base[k1] + s.sides[1].vertices[i]);
  }
  std::vector<int32_t> class_of(n3, -1);
  for (size_t k = 0; k < patches.size(); ++k)
    for (int32_t i = 0; i < patches[k].num_vertices(); ++i) {
      const int32_t v = patches[k].vertex3d(i), c = classes.root(base[k] + i);
      if (class_of[v] < 0) class_of[v] = c;
      else if (class_of[v] != c)
        return "3D vertex " + std::to_string(v) + " joins pattern vertices that no seam sews together (" +
               patch_name(patches[k]) + ", vertex " + std::to_string(i) + ")";
    }
  return {};
}

std::string Model::validity_problem() const {
  if (const std::string why = pattern.validity_problem(); !why.empty()) return "pattern: " + why;
  if (pattern.patches.empty())  // an empty canvas
    return mesh.num_vertices() == 0 && mesh.tri.empty() ? "" : "the 3D mesh has vertices or faces but there is no pattern";
  const int32_t n3 = pattern.num_vertices3d();
  if (mesh.num_vertices() != n3)
    return "the 3D mesh has " + std::to_string(mesh.num_vertices()) + " vertices for the pattern's " + std::to_string(n3);
  if (mesh.y.size() != mesh.x.size() || mesh.z.size() != mesh.x.size()) return "the 3D mesh's position arrays differ in size";
  if (!mesh.all_finite()) return "a 3D position is not finite";
  // The 3D triangles are the pattern's, through vertex3d, in patch order (Model::compile).
  size_t f = 0;
  for (const Patch& p : pattern.patches)
    for (const auto& t : p.triangles()) {
      if (f >= mesh.tri.size()) return "the 3D mesh has fewer triangles than the pattern";
      for (int k = 0; k < 3; ++k)
        if (mesh.tri[f][k] != p.vertex3d(t[k]))
          return "3D triangle " + std::to_string(f) + " is not " + patch_name(p) + "'s triangle through vertex3d";
      ++f;
    }
  if (f != mesh.tri.size()) return "the 3D mesh has more triangles than the pattern";
  const size_t ne = mesh.edge_v0.size();
  if (mesh.rest.size() != ne || mesh.edge_v1.size() != ne || mesh.edge_f0.size() != ne || mesh.edge_f1.size() != ne)
    return "the 3D mesh's edge arrays differ in size";
  if (!mesh.seam.empty() && mesh.seam.size() != ne) return "the seam flags are not one per edge";
  if (!mesh.pinned.empty() && mesh.pinned.size() != mesh.x.size()) return "the pin flags are not one per vertex";
  if (mesh.vf_offset.size() != mesh.x.size() + 1 || mesh.ve_offset.size() != mesh.x.size() + 1)
    return "the 3D mesh's adjacency is not compiled for its vertices";
  for (size_t e = 0; e < ne; ++e) {
    if (!(mesh.rest[e] > 0.0f) || !std::isfinite(mesh.rest[e]))
      return "3D edge " + std::to_string(e) + " has rest length " + std::to_string(mesh.rest[e]);
    if (mesh.edge_f1[e] < 0) return "3D edge " + std::to_string(e) + " has one face: the surface is open there";
  }
  for (size_t v = 0; v < mesh.x.size(); ++v)
    if (mesh.vf_offset[v + 1] <= mesh.vf_offset[v]) return "3D vertex " + std::to_string(v) + " is on no face";
  // Attachments: a pinned vertex held on a triangle of the mesh (not its own part's), by weights that
  // sum to one.
  for (size_t k = 0; k < attachments.size(); ++k) {
    const Attachment& a = attachments[k];
    const std::string what = "attachment " + std::to_string(k) + " (" + a.part + ")";
    if (a.vertex < 0 || a.vertex >= n3) return what + " holds no 3D vertex";
    if (mesh.pinned.empty() || !mesh.pinned[a.vertex]) return what + ": its vertex is not pinned";
    for (int32_t v : a.on)
      if (v < 0 || v >= n3 || v == a.vertex) return what + " is held on no triangle of the mesh";
    if (mesh.find_edge(a.on[0], a.on[1]) < 0 || mesh.find_edge(a.on[1], a.on[2]) < 0 || mesh.find_edge(a.on[2], a.on[0]) < 0)
      return what + " is held on three vertices that are no triangle of the mesh";
    if (!a.weights.allFinite() || std::abs(a.weights.sum() - 1.0) > 1e-6 || a.weights.minCoeff() < -1e-9)
      return what + " has weights that are not barycentric";
  }
  // The two faces of an edge run along it in opposite directions: the surface is oriented (every patch
  // read counter-clockwise from the fabric's outside).
  for (size_t e = 0; e < ne; ++e) {
    const int32_t a = mesh.edge_v0[e], b = mesh.edge_v1[e];
    if (runs(mesh.tri[mesh.edge_f0[e]], a, b) == runs(mesh.tri[mesh.edge_f1[e]], a, b))
      return "the two faces of 3D edge " + std::to_string(a) + "-" + std::to_string(b) +
             " run the same way along it: a patch is turned over";
  }
  // Every pattern edge is a 3D edge, whose rest length is the pattern's (the mean where several pattern
  // edges are sewn onto it).
  std::vector<double> length(ne, 0.0);
  std::vector<int32_t> count(ne, 0);
  for (const Patch& p : pattern.patches) {
    const auto& pm = p.mesh();
    for (const auto e : pm.edges()) {
      const auto h = pm.halfedge_handle(e, 0);
      const int32_t i = pm.from_vertex_handle(h).idx(), j = pm.to_vertex_handle(h).idx();
      const int32_t a = p.vertex3d(i), b = p.vertex3d(j);
      const int32_t e3 = mesh.find_edge(a, b);
      if (e3 < 0)
        return patch_name(p) + ": its edge between 3D vertices " + std::to_string(a) + " and " + std::to_string(b) + " is not a 3D edge";
      length[e3] += (p.uv(i) - p.uv(j)).norm();
      ++count[e3];
    }
  }
  for (size_t e = 0; e < ne; ++e) {
    if (count[e] == 0) return "3D edge " + std::to_string(e) + " comes from no pattern edge";
    const double mean = length[e] / count[e];
    if (!(std::abs(mesh.rest[e] - mean) <= 1e-5 * mean))
      return "3D edge " + std::to_string(e) + " has rest length " + std::to_string(mesh.rest[e]) +
             " where the pattern gives " + std::to_string(mean) + " (rest lengths not updated?)";
  }
  return {};
}

}  // namespace plushie
