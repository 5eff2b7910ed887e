// Taubin smoothing kernel (surface_smoothing.hpp).
//
// Reads:  x, y, z, ve_offset/ve_edge, edge_v0/edge_v1, pinned      Writes: x, y, z (whole arrays swapped)
// (each vertex's neighbours are read off the edges once, into a CSR list of vertex ids)
//
// Each pass is a parallel_for in which vertex v reads the positions of the previous pass only and writes
// only its own slot of the next arrays; its neighbours are summed in CSR order. No element is written by
// two tasks and every sum runs in a fixed order, so the result is bit-identical for any thread count.
#include "engine/geom/surface_smoothing.hpp"

#include <vector>

#include "engine/core/parallel.hpp"

namespace plushie {

void smooth_facets(SimMesh& m, int pairs) {
  const int32_t n = m.num_vertices();
  std::vector<float> next_x(n), next_y(n), next_z(n);
  // Each vertex's neighbours in CSR order, read once instead of through the edges on every pass (the
  // 200k star's refinement: 56 passes).
  std::vector<int32_t> neighbour(m.ve_edge.size());
  par::parallel_for(0, n, 4096, [&](const par::Range& r) {
    for (int32_t v = r.begin(); v != r.end(); ++v)
      for (int32_t k = m.ve_offset[v]; k < m.ve_offset[v + 1]; ++k) neighbour[k] = m.other_end(m.ve_edge[k]);
  });
  for (int pass = 0; pass < 2 * pairs; ++pass) {
    const float weight = pass % 2 == 0 ? 0.5f : -0.53f;
    par::parallel_for(0, n, 4096, [&](const par::Range& r) {
      for (int32_t v = r.begin(); v != r.end(); ++v) {
        float sx = 0, sy = 0, sz = 0;
        const int32_t count = m.ve_offset[v + 1] - m.ve_offset[v];
        for (int32_t k = m.ve_offset[v]; k < m.ve_offset[v + 1]; ++k) {
          const int32_t w = neighbour[k];
          sx += m.x[w];
          sy += m.y[w];
          sz += m.z[w];
        }
        if (count == 0 || m.pinned[v]) {
          next_x[v] = m.x[v], next_y[v] = m.y[v], next_z[v] = m.z[v];
          continue;
        }
        next_x[v] = m.x[v] + weight * (sx / count - m.x[v]);
        next_y[v] = m.y[v] + weight * (sy / count - m.y[v]);
        next_z[v] = m.z[v] + weight * (sz / count - m.z[v]);
      }
    });
    m.x.swap(next_x);
    m.y.swap(next_y);
    m.z.swap(next_z);
  }
}

}  // namespace plushie
