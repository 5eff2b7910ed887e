#pragma once
// Per-cycle scratch arrays of the paper-cycle kernels (the hot, streamed state), kept apart from the
// SimMesh's topology. Sized once per topology by resize().
#include <cstdint>
#include <vector>

#include "engine/core/sim_mesh.hpp"

namespace plushie {

struct SimWorkspace {
  // per face: area-weighted normal A(f) n(f) = (p1 - p0) x (p2 - p0) / 2, and the area A(f)
  std::vector<float> face_nx, face_ny, face_nz, face_area;
  // per edge: weight A(left face) + A(right face) of equation 2, and the displacement t of equation 3 for
  // edge_v0 (edge_v1 receives its negative)
  std::vector<float> edge_w, edge_tx, edge_ty, edge_tz;
  // per vertex: sum of incident edge weights (the denominator of equation 2)
  std::vector<float> vertex_wsum;

  void resize(const SimMesh& m) {
    face_nx.resize(m.num_faces()); face_ny.resize(m.num_faces());
    face_nz.resize(m.num_faces()); face_area.resize(m.num_faces());
    edge_w.resize(m.num_edges()); edge_tx.resize(m.num_edges());
    edge_ty.resize(m.num_edges()); edge_tz.resize(m.num_edges());
    vertex_wsum.resize(m.num_vertices());
  }
};

// Grain sizes of the parallel loops: below these a range runs on one thread (at the paper's 2k vertices
// two threads with smaller grains were slower than one; docs/performance.md).
inline constexpr int32_t kVertexGrain = 4096;
inline constexpr int32_t kEdgeGrain = 8192;
inline constexpr int32_t kFaceGrain = 8192;

}  // namespace plushie
