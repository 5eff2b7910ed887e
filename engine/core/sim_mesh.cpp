#include "engine/core/sim_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace plushie {

void SimMesh::build_topology() {
  const int32_t nv = num_vertices();
  if (static_cast<int32_t>(y.size()) != nv || static_cast<int32_t>(z.size()) != nv)
    throw std::logic_error("SimMesh: x, y, z differ in size");
  pinned.assign(nv, 0);
  seam.clear();  // known only to the pattern (Model::compile)
  face_origin.clear();

  // Unique edges: (min, max, face) records bucketed by their smaller vertex (faces ascending within a
  // bucket, as they are visited in order), each bucket sorted by the larger vertex, equal keys merged:
  // the order of a full sort by (min, max, face), at a fifth of its time on 200k vertices.
  struct HalfRec {
    int32_t b, f;
  };
  std::vector<int32_t> bucket(nv + 1, 0);
  for (int32_t f = 0; f < num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = tri[f][k], b = tri[f][(k + 1) % 3];
      if (a < 0 || a >= nv || b < 0 || b >= nv || a == b) throw std::logic_error("SimMesh: bad triangle");
      ++bucket[std::min(a, b) + 1];
    }
  }
  for (int32_t v = 0; v < nv; ++v) bucket[v + 1] += bucket[v];
  std::vector<HalfRec> recs(bucket[nv]);
  {
    std::vector<int32_t> fill(bucket.begin(), bucket.end() - 1);
    for (int32_t f = 0; f < num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int32_t a = tri[f][k], b = tri[f][(k + 1) % 3];
        recs[fill[std::min(a, b)]++] = {std::max(a, b), f};
      }
  }
  edge_v0.clear(); edge_v1.clear(); edge_f0.clear(); edge_f1.clear();
  for (int32_t a = 0; a < nv; ++a) {
    const auto first = recs.begin() + bucket[a], last = recs.begin() + bucket[a + 1];
    std::stable_sort(first, last, [](const HalfRec& l, const HalfRec& r) { return l.b < r.b; });
    for (auto i = first; i != last;) {
      auto j = i + 1;
      while (j != last && j->b == i->b) ++j;
      if (j - i > 2) throw std::logic_error("SimMesh: non-manifold edge");
      edge_v0.push_back(a);
      edge_v1.push_back(i->b);
      edge_f0.push_back(i->f);
      edge_f1.push_back(j - i == 2 ? (i + 1)->f : -1);
      i = j;
    }
  }

  // Vertex -> faces CSR (faces come out ascending because f is visited in order).
  vf_offset.assign(nv + 1, 0);
  for (const auto& t : tri)
    for (int k = 0; k < 3; ++k) ++vf_offset[t[k] + 1];
  for (int32_t v = 0; v < nv; ++v) vf_offset[v + 1] += vf_offset[v];
  vf_face.assign(vf_offset[nv], 0);
  {
    std::vector<int32_t> fill(vf_offset.begin(), vf_offset.end() - 1);
    for (int32_t f = 0; f < num_faces(); ++f)
      for (int k = 0; k < 3; ++k) vf_face[fill[tri[f][k]]++] = f;
  }

  // Vertex -> edges CSR, encoded e*2+side.
  ve_offset.assign(nv + 1, 0);
  for (int32_t e = 0; e < num_edges(); ++e) {
    ++ve_offset[edge_v0[e] + 1];
    ++ve_offset[edge_v1[e] + 1];
  }
  for (int32_t v = 0; v < nv; ++v) ve_offset[v + 1] += ve_offset[v];
  ve_edge.assign(ve_offset[nv], 0);
  {
    std::vector<int32_t> fill(ve_offset.begin(), ve_offset.end() - 1);
    for (int32_t e = 0; e < num_edges(); ++e) {
      ve_edge[fill[edge_v0[e]]++] = e * 2;
      ve_edge[fill[edge_v1[e]]++] = e * 2 + 1;
    }
  }

  // Greedy vertex colouring in ascending vertex order: deterministic, and at most max degree + 1 colours.
  std::vector<int32_t> color(nv, -1);
  int32_t ncolors = 0;
  {
    std::vector<int32_t> used_by(64, -1);
    for (int32_t v = 0; v < nv; ++v) {
      for (int32_t k = ve_offset[v]; k < ve_offset[v + 1]; ++k) {
        const int32_t c = color[other_end(ve_edge[k])];
        if (c >= 0) {
          if (c >= static_cast<int32_t>(used_by.size())) used_by.resize(c + 1, -1);
          used_by[c] = v;
        }
      }
      int32_t c = 0;
      while (c < static_cast<int32_t>(used_by.size()) && used_by[c] == v) ++c;
      color[v] = c;
      ncolors = std::max(ncolors, c + 1);
    }
  }
  color_offset.assign(ncolors + 1, 0);
  for (int32_t v = 0; v < nv; ++v) ++color_offset[color[v] + 1];
  for (int32_t c = 0; c < ncolors; ++c) color_offset[c + 1] += color_offset[c];
  color_vertex.assign(nv, 0);
  {
    std::vector<int32_t> fill(color_offset.begin(), color_offset.end() - 1);
    for (int32_t v = 0; v < nv; ++v) color_vertex[fill[color[v]]++] = v;
  }

  rest.resize(num_edges());
  for (int32_t e = 0; e < num_edges(); ++e) {
    const int32_t a = edge_v0[e], b = edge_v1[e];
    rest[e] = std::hypot(x[a] - x[b], y[a] - y[b], z[a] - z[b]);
  }
}

int32_t SimMesh::find_edge(int32_t a, int32_t b) const {
  const int32_t lo = std::min(a, b), hi = std::max(a, b);
  for (int32_t k = ve_offset[lo]; k < ve_offset[lo + 1]; ++k) {
    const int32_t e = ve_edge[k] >> 1;
    if (edge_v0[e] == lo && edge_v1[e] == hi) return e;
  }
  return -1;
}

double SimMesh::mean_rest_length() const {
  if (rest.empty()) return 0.0;
  double s = 0.0;
  for (float r : rest) s += r;
  return s / static_cast<double>(rest.size());
}

double SimMesh::max_stretch() const {
  double worst = 0.0;
  for (int32_t e = 0; e < num_edges(); ++e) {
    const int32_t a = edge_v0[e], b = edge_v1[e];
    const double len = std::hypot(double(x[a]) - x[b], double(y[a]) - y[b], double(z[a]) - z[b]);
    if (rest[e] > 0) worst = std::max(worst, len / rest[e] - 1.0);
  }
  return worst;
}

double SimMesh::volume() const {
  double v = 0.0;
  for (const auto& t : tri) {
    const double ax = x[t[0]], ay = y[t[0]], az = z[t[0]];
    const double bx = x[t[1]], by = y[t[1]], bz = z[t[1]];
    const double cx = x[t[2]], cy = y[t[2]], cz = z[t[2]];
    v += ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx);
  }
  return v / 6.0;
}

bool SimMesh::all_finite() const {
  for (int32_t v = 0; v < num_vertices(); ++v)
    if (!std::isfinite(x[v]) || !std::isfinite(y[v]) || !std::isfinite(z[v])) return false;
  return true;
}

}  // namespace plushie
