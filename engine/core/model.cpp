#include "engine/core/model.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <string>

#include "engine/core/parallel.hpp"

namespace plushie {

double Model::size() const {
  Eigen::AlignedBox3d box;
  for (int32_t v = 0; v < mesh.num_vertices(); ++v) box.extend(world(v));
  return box.isEmpty() ? 0.0 : box.diagonal().norm();
}


void Model::compile() {
  const int32_t nv = pattern.num_vertices3d();
  if (mesh.num_vertices() != nv)
    throw std::logic_error("Model::compile: " + std::to_string(mesh.num_vertices()) + " positions for " +
                           std::to_string(nv) + " 3D vertices");
  mesh.tri.clear();
  for (const auto& p : pattern.patches)
    for (const auto& t : p.triangles())
      mesh.tri.push_back({p.vertex3d(t[0]), p.vertex3d(t[1]), p.vertex3d(t[2])});
  mesh.build_topology();

  // Map every pattern edge to its 3D edge, once per topology, so rest-length updates are a flat pass.
  rest_sources_.clear();
  std::atomic<bool> missing{false};
  for (int32_t pi = 0; pi < static_cast<int32_t>(pattern.patches.size()); ++pi) {
    const Patch& patch = pattern.patches[pi];
    const auto& pm = patch.mesh();
    const size_t base = rest_sources_.size();
    const int32_t ne = static_cast<int32_t>(pm.n_edges());
    rest_sources_.resize(base + static_cast<size_t>(ne));
    par::parallel_for(0, ne, 8192, [&](const par::Range& r) {
      for (int32_t i = r.begin(); i != r.end(); ++i) {
        const auto h = pm.halfedge_handle(PatchMesh::EdgeHandle(i), 0);
        const int32_t a = pm.from_vertex_handle(h).idx(), b = pm.to_vertex_handle(h).idx();
        const int32_t e = mesh.find_edge(patch.vertex3d(a), patch.vertex3d(b));
        if (e < 0) missing.store(true, std::memory_order_relaxed);
        rest_sources_[base + i] = {pi, a, b, e};
      }
    });
  }
  if (missing) throw std::logic_error("Model::compile: pattern edge missing from the 3D mesh");
  rest_count_.assign(mesh.num_edges(), 0.0f);
  for (const auto& s : rest_sources_) rest_count_[s.edge] += 1.0f;
  // An edge that two patch sides map onto is sewn: the seam's fabric (doubled, with its allowance folded
  // inside) resists bending along it.
  mesh.seam.assign(mesh.num_edges(), 0);
  for (int32_t e = 0; e < mesh.num_edges(); ++e) mesh.seam[e] = rest_count_[e] >= 2.0f;
  update_rest_lengths();
  for (const Attachment& a : attachments)
    if (a.vertex >= 0 && a.vertex < mesh.num_vertices()) mesh.pinned[a.vertex] = 1;
}

double Model::follow_attachments() {
  double moved = 0.0;
  const int32_t nv = mesh.num_vertices();
  for (const Attachment& a : attachments) {
    if (a.vertex < 0 || a.vertex >= nv) continue;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    bool ok = true;
    for (int c = 0; c < 3; ++c) {
      if (a.on[c] < 0 || a.on[c] >= nv) ok = false;
      else p += a.weights[c] * world(a.on[c]);
    }
    if (!ok) continue;
    moved = std::max(moved, (p - world(a.vertex)).norm());
    set_world(a.vertex, p);
    mesh.pinned[a.vertex] = 1;
  }
  return moved;
}

void Model::update_rest_lengths() {
  std::vector<double> sum(mesh.num_edges(), 0.0);
  for (const auto& s : rest_sources_) {
    const auto& p = pattern.patches[s.patch_index];
    sum[s.edge] += (p.uv(s.a) - p.uv(s.b)).norm();
  }
  for (int32_t e = 0; e < mesh.num_edges(); ++e)
    mesh.rest[e] = rest_count_[e] > 0 ? static_cast<float>(sum[e] / rest_count_[e]) : mesh.rest[e];
}

}  // namespace plushie
