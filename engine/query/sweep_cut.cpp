#include "engine/query/sweep_cut.hpp"

#include <cmath>
#include <stdexcept>

namespace plushie {

std::vector<double> sweep_sides(const Model& model, const View& view, const Polyline2& stroke, double min_gap) {
  const PolygonDistance curve(stroke, false);
  const int32_t n = model.mesh.num_vertices();
  std::vector<double> side(n);
  for (int32_t v = 0; v < n; ++v) {
    const double s = curve.signed_distance(view.to_view(model.world(v)).head<2>());
    side[v] = std::abs(s) >= min_gap ? s : (s >= 0 ? min_gap : -min_gap);
  }
  return side;
}

std::vector<SweepLoop> sweep_loops(const Model& model, const View& view, const Polyline2& stroke,
                                   const std::vector<double>& sides) {
  const SimMesh& mesh = model.mesh;
  if (static_cast<int32_t>(sides.size()) != mesh.num_vertices())
    throw std::invalid_argument("sweep_loops: one side per 3D vertex");
  const PolygonDistance curve(stroke, false);
  const std::vector<double> at = cumulative_lengths(stroke);
  auto crossing_on = [&](int32_t e) {
    SweepCrossing c;
    c.edge = e;
    const double a = sides[mesh.edge_v0[e]], b = sides[mesh.edge_v1[e]];
    c.t = a / (a - b);
    c.world = (1.0 - c.t) * model.world(mesh.edge_v0[e]) + c.t * model.world(mesh.edge_v1[e]);
    const Eigen::Vector3d seen = view.to_view(c.world);
    const auto [k, q] = curve.closest(seen.head<2>());
    c.along = at[static_cast<size_t>(k)] + (q - stroke[static_cast<size_t>(k)]).norm();
    c.depth = seen.z();
    return c;
  };
  auto crossed = [&](int32_t e) { return (sides[mesh.edge_v0[e]] > 0) != (sides[mesh.edge_v1[e]] > 0); };
  // In a face (counter-clockwise from outside), the walk enters through the edge that goes from the
  // removed side to the kept one and leaves through the one that goes back: the kept corner is then on
  // the walk's left.
  auto exit_edge = [&](int32_t f) {
    const auto& t = mesh.tri[f];
    for (int i = 0; i < 3; ++i) {
      const int32_t a = t[i], b = t[(i + 1) % 3];
      if (sides[a] > 0 && sides[b] < 0) return mesh.find_edge(a, b);
    }
    return -1;
  };
  std::vector<uint8_t> used(mesh.num_edges(), 0);
  std::vector<SweepLoop> loops;
  for (int32_t start = 0; start < mesh.num_edges(); ++start) {
    if (used[start] || !crossed(start)) continue;
    SweepLoop loop;
    // Start in the face that start is the entering edge of: the one in which it runs from removed to kept.
    auto entering_face = [&](int32_t e) {
      for (int32_t f : {mesh.edge_f0[e], mesh.edge_f1[e]})
        if (f >= 0 && exit_edge(f) != e) return f;
      return -1;
    };
    int32_t e = start, f = entering_face(start);
    while (true) {
      used[e] = 1;
      loop.crossings.push_back(crossing_on(e));
      if (f < 0) break;  // the mesh ends here (an open mesh): an open loop
      loop.faces.push_back(f);
      const int32_t next = exit_edge(f);
      if (next < 0) break;
      if (next == start) {
        loop.closed = true;
        break;
      }
      if (used[next]) break;  // met another walk: not on a manifold mesh
      e = next;
      f = mesh.edge_f0[e] == f ? mesh.edge_f1[e] : mesh.edge_f0[e];
    }
    if (!loop.closed && !loop.faces.empty() && loop.faces.size() == loop.crossings.size()) loop.faces.pop_back();
    loops.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace plushie
