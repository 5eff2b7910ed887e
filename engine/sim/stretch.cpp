// Stretch-only edge kernel (paper, equations 2 and 3).
//
// Reads:  x, y, z, rest, edge_v0/edge_v1/edge_f0/edge_f1, ve_offset/ve_edge, pinned, ws.face_area
// Writes: ws.edge_w, ws.vertex_wsum (once per cycle); ws.edge_t* then x, y, z (every iteration)
//
// One iteration is two parallel passes (Jacobi, not Gauss-Seidel):
//   edges:    edge e computes t_e = 0.5 (v1 - v0) (|v1 - v0| - l_e) / |v1 - v0| when stretched, else 0,
//             from positions this pass does not write, into its own slot;
//   vertices: vertex v gathers +t_e or -t_e of its edges through the CSR in ascending order, weighted by
//             A(left) + A(right), and writes only its own position.
// Each output has exactly one writer and each sum a fixed order, so results are bit-identical for every
// thread count (tests/engine/kernels.cpp checks 1 against 2 threads).
#include "engine/sim/stretch.hpp"


#include <cmath>

#include "engine/core/parallel.hpp"

namespace plushie {

void compute_edge_weights(const SimMesh& m, SimWorkspace& ws) {
  par::parallel_for(0, m.num_edges(), kEdgeGrain, [&](const auto& r) {
    for (int32_t e = r.begin(); e != r.end(); ++e) {
      float w = ws.face_area[m.edge_f0[e]];
      if (m.edge_f1[e] >= 0) w += ws.face_area[m.edge_f1[e]];
      ws.edge_w[e] = w;
    }
  });
  par::parallel_for(0, m.num_vertices(), kVertexGrain, [&](const auto& r) {
    for (int32_t v = r.begin(); v != r.end(); ++v) {
      float s = 0;
      for (int32_t k = m.ve_offset[v]; k < m.ve_offset[v + 1]; ++k) s += ws.edge_w[m.ve_edge[k] >> 1];
      ws.vertex_wsum[v] = s;
    }
  });
}

void stretch_iteration(SimMesh& m, SimWorkspace& ws, float beta) {
  par::parallel_for(0, m.num_edges(), kEdgeGrain, [&](const auto& r) {
    for (int32_t e = r.begin(); e != r.end(); ++e) {
      const int32_t a = m.edge_v0[e], b = m.edge_v1[e];
      const float dx = m.x[b] - m.x[a], dy = m.y[b] - m.y[a], dz = m.z[b] - m.z[a];
      const float len = std::sqrt(dx * dx + dy * dy + dz * dz);
      const float excess = len - m.rest[e];
      const float s = (excess > 0.0f && len > 0.0f) ? 0.5f * excess / len : 0.0f;
      ws.edge_tx[e] = s * dx;
      ws.edge_ty[e] = s * dy;
      ws.edge_tz[e] = s * dz;
    }
  });
  par::parallel_for(0, m.num_vertices(), kVertexGrain, [&](const auto& r) {
    for (int32_t v = r.begin(); v != r.end(); ++v) {
      if (m.pinned[v] || ws.vertex_wsum[v] <= 0.0f) continue;
      float sx = 0, sy = 0, sz = 0;
      for (int32_t k = m.ve_offset[v]; k < m.ve_offset[v + 1]; ++k) {
        const int32_t code = m.ve_edge[k];
        const int32_t e = code >> 1;
        const float w = (code & 1) ? -ws.edge_w[e] : ws.edge_w[e];
        sx += w * ws.edge_tx[e];
        sy += w * ws.edge_ty[e];
        sz += w * ws.edge_tz[e];
      }
      const float s = beta / ws.vertex_wsum[v];
      m.x[v] += s * sx;
      m.y[v] += s * sy;
      m.z[v] += s * sz;
    }
  });
}

void stretch_sweep(SimMesh& m, const SimWorkspace& ws, float beta, bool stretched_only) {
  for (int32_t c = 0; c < m.num_colors(); ++c) {
    par::parallel_for(m.color_offset[c], m.color_offset[c + 1], kVertexGrain, [&](const auto& r) {
      for (int32_t k = r.begin(); k != r.end(); ++k) {
        const int32_t v = m.color_vertex[k];
        if (m.pinned[v] || (!stretched_only && ws.vertex_wsum[v] <= 0.0f)) continue;
        const float vx = m.x[v], vy = m.y[v], vz = m.z[v];
        float sx = 0, sy = 0, sz = 0, active_w = 0;
        for (int32_t j = m.ve_offset[v]; j < m.ve_offset[v + 1]; ++j) {
          const int32_t code = m.ve_edge[j];
          const int32_t e = code >> 1, o = m.other_end(code);
          const float dx = m.x[o] - vx, dy = m.y[o] - vy, dz = m.z[o] - vz;
          const float len = std::sqrt(dx * dx + dy * dy + dz * dz);
          const float excess = len - m.rest[e];
          if (excess <= 0.0f || len <= 0.0f) continue;
          const float w = stretched_only ? 1.0f : ws.edge_w[e];
          const float s = w * 0.5f * excess / len;
          sx += s * dx;
          sy += s * dy;
          sz += s * dz;
          active_w += w;
        }
        const float denom = stretched_only ? active_w : ws.vertex_wsum[v];
        if (denom <= 0.0f) continue;
        const float s = beta / denom;
        m.x[v] = vx + s * sx;
        m.y[v] = vy + s * sy;
        m.z[v] = vz + s * sz;
      }
    });
  }
}

}  // namespace plushie
