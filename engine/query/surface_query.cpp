#include "engine/query/surface_query.hpp"

#include <algorithm>
#include <cmath>

namespace plushie {

SurfaceQuery::SurfaceQuery(const Model& model, const View& view) : model_(model) {
  const SimMesh& mesh = model.mesh;
  const int32_t nv = mesh.num_vertices(), nf = mesh.num_faces();
  seen_.resize(nv);
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (int32_t v = 0; v < nv; ++v) {
    seen_[v] = view.to_view(model.world(v));
    lo = lo.cwiseMin(seen_[v].head<2>());
    hi = hi.cwiseMax(seen_[v].head<2>());
  }
  for (int32_t pi = 0, first = 0; pi < static_cast<int32_t>(model.pattern.patches.size()); ++pi) {
    const auto tris = model.pattern.patches[pi].triangles();  // the faces' corners in order (Model::compile)
    for (const auto& t : tris) {
      face_patch_.push_back(pi);
      face_first_.push_back(first);
      face_corners_.push_back(t);
    }
    first += static_cast<int32_t>(tris.size());
  }
  if (nf == 0 || static_cast<int32_t>(face_corners_.size()) != nf || !lo.allFinite() || !hi.allFinite()) return;
  // Cells about two mean triangles wide: a point's cell holds a few dozen triangles at most.
  double edge = 0.0;
  for (int32_t f = 0; f < nf; ++f) {
    const auto& t = mesh.tri[f];
    edge += (seen_[t[0]] - seen_[t[1]]).head<2>().norm();
  }
  edge /= nf;
  const Eigen::Vector2d ext = hi - lo;
  cell_ = std::max({2.0 * edge, ext.maxCoeff() / 2048.0, 1e-9});
  lo_ = lo;
  nx_ = static_cast<int>(ext.x() / cell_) + 1;
  ny_ = static_cast<int>(ext.y() / cell_) + 1;
  auto cells_of = [&](int32_t f, auto&& visit) {
    const auto& t = mesh.tri[f];
    const Eigen::Vector2d a = seen_[t[0]].head<2>(), b = seen_[t[1]].head<2>(), c = seen_[t[2]].head<2>();
    const Eigen::Vector2d flo = a.cwiseMin(b).cwiseMin(c), fhi = a.cwiseMax(b).cwiseMax(c);
    const int x0 = std::clamp(static_cast<int>((flo.x() - lo_.x()) / cell_), 0, nx_ - 1);
    const int x1 = std::clamp(static_cast<int>((fhi.x() - lo_.x()) / cell_), 0, nx_ - 1);
    const int y0 = std::clamp(static_cast<int>((flo.y() - lo_.y()) / cell_), 0, ny_ - 1);
    const int y1 = std::clamp(static_cast<int>((fhi.y() - lo_.y()) / cell_), 0, ny_ - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) visit(static_cast<size_t>(y) * nx_ + x);
  };
  start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
  for (int32_t f = 0; f < nf; ++f) cells_of(f, [&](size_t c) { ++start_[c + 1]; });
  for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  faces_.resize(static_cast<size_t>(start_.back()));
  std::vector<int32_t> next(start_.begin(), start_.end() - 1);
  for (int32_t f = 0; f < nf; ++f) cells_of(f, [&](size_t c) { faces_[next[c]++] = f; });
}

SurfaceHit SurfaceQuery::at(const Eigen::Vector2d& p) const {
  SurfaceHit best;
  if (nx_ == 0 || !p.allFinite()) return best;
  const int x = static_cast<int>(std::floor((p.x() - lo_.x()) / cell_));
  const int y = static_cast<int>(std::floor((p.y() - lo_.y()) / cell_));
  if (x < 0 || y < 0 || x >= nx_ || y >= ny_) return best;
  const size_t c = static_cast<size_t>(y) * nx_ + x;
  const SimMesh& mesh = model_.mesh;
  for (int32_t k = start_[c]; k < start_[c + 1]; ++k) {
    const int32_t f = faces_[k];
    const auto& t = mesh.tri[f];
    const Eigen::Vector2d a = seen_[t[0]].head<2>(), b = seen_[t[1]].head<2>(), cc = seen_[t[2]].head<2>();
    // Barycentric weights in the view plane; a triangle seen edge-on (no area) is not hit.
    const double det = (b - a).x() * (cc - a).y() - (b - a).y() * (cc - a).x();
    if (std::abs(det) < 1e-300) continue;
    const double wb = ((p - a).x() * (cc - a).y() - (p - a).y() * (cc - a).x()) / det;
    const double wc = ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) / det;
    const double wa = 1.0 - wb - wc;
    constexpr double kEdge = -1e-12;  // a point on a shared edge hits both triangles; either will do
    if (wa < kEdge || wb < kEdge || wc < kEdge) continue;
    const double depth = wa * seen_[t[0]].z() + wb * seen_[t[1]].z() + wc * seen_[t[2]].z();
    if (best.hit && depth <= best.depth) continue;
    best.hit = true;
    best.face = f;
    best.weights = {wa, wb, wc};
    best.depth = depth;
  }
  if (!best.hit) return best;
  const auto& t = mesh.tri[best.face];
  best.world = best.weights[0] * model_.world(t[0]) + best.weights[1] * model_.world(t[1]) + best.weights[2] * model_.world(t[2]);
  const int32_t pi = face_patch_[best.face];
  const Patch& patch = model_.pattern.patches[pi];
  best.patch = patch.id;
  best.patch_triangle = best.face - face_first_[best.face];
  const auto& pt = face_corners_[best.face];
  best.uv = best.weights[0] * patch.uv(pt[0]) + best.weights[1] * patch.uv(pt[1]) + best.weights[2] * patch.uv(pt[2]);
  return best;
}

std::vector<SurfaceHit> SurfaceQuery::along(const Polyline2& stroke) const {
  std::vector<SurfaceHit> hits;
  hits.reserve(stroke.size());
  for (const auto& p : stroke) hits.push_back(at(p));
  return hits;
}

}  // namespace plushie
