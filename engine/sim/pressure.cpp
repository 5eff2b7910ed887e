// Pressure kernel (paper, equation 1).
//
// Reads:  x, y, z, tri, vf_offset/vf_face, pinned         Writes: ws.face_n*, ws.face_area; then x, y, z
//
// Two passes, each a parallel_for over disjoint outputs:
//   faces:    face f writes only its own A(f) n(f) and A(f), read from positions that are not written
//             in this pass;
//   vertices: vertex v gathers its faces through the CSR in ascending face order and writes only v.
// No element is written by two tasks and every sum runs in a fixed order, so the result is bit-identical
// for any thread count or partitioning.
#include "engine/sim/pressure.hpp"


#include <cmath>

#include "engine/core/parallel.hpp"

namespace plushie {

void compute_face_geometry(const SimMesh& m, SimWorkspace& ws) {
  par::parallel_for(0, m.num_faces(), kFaceGrain, [&](const auto& r) {
    for (int32_t f = r.begin(); f != r.end(); ++f) {
      const auto& t = m.tri[f];
      const float ax = m.x[t[1]] - m.x[t[0]], ay = m.y[t[1]] - m.y[t[0]], az = m.z[t[1]] - m.z[t[0]];
      const float bx = m.x[t[2]] - m.x[t[0]], by = m.y[t[2]] - m.y[t[0]], bz = m.z[t[2]] - m.z[t[0]];
      const float nx = 0.5f * (ay * bz - az * by), ny = 0.5f * (az * bx - ax * bz), nz = 0.5f * (ax * by - ay * bx);
      ws.face_nx[f] = nx;
      ws.face_ny[f] = ny;
      ws.face_nz[f] = nz;
      ws.face_area[f] = std::sqrt(nx * nx + ny * ny + nz * nz);
    }
  });
}

void apply_pressure(SimMesh& m, const SimWorkspace& ws, float alpha) {
  par::parallel_for(0, m.num_vertices(), kVertexGrain, [&](const auto& r) {
    for (int32_t v = r.begin(); v != r.end(); ++v) {
      if (m.pinned[v]) continue;
      // sum A(f) n(f) is the sum of the area-weighted normals; divide by sum A(f).
      float sx = 0, sy = 0, sz = 0, sa = 0;
      for (int32_t k = m.vf_offset[v]; k < m.vf_offset[v + 1]; ++k) {
        const int32_t f = m.vf_face[k];
        sx += ws.face_nx[f];
        sy += ws.face_ny[f];
        sz += ws.face_nz[f];
        sa += ws.face_area[f];
      }
      if (sa <= 0.0f) continue;
      const float s = alpha / sa;
      m.x[v] += s * sx;
      m.y[v] += s * sy;
      m.z[v] += s * sz;
    }
  });
}

}  // namespace plushie
