// TriangleLocator (triangle_locator.hpp): a uniform grid of triangle bounding boxes, searched in rings.
#include "engine/geom/triangle_locator.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace plushie {

TriangleLocator::TriangleLocator(const std::vector<Eigen::Vector2d>& uv, const std::vector<std::array<int32_t, 3>>& tris,
                                 double cell)
    : uv_(uv), tris_(tris) {
  if (tris.empty() || uv.empty()) {
    offset_.assign(2, 0);
    return;
  }
  Eigen::AlignedBox2d box;
  for (const auto& p : uv) box.extend(p);
  lo_ = box.min();
  // At most 2048 cells a side (a fine mesh's cells then hold a few hundred triangles, still fast).
  cell_ = std::max({cell, box.sizes().maxCoeff() / 2048.0, 1e-12});
  nx_ = static_cast<int>(box.sizes().x() / cell_) + 1;
  ny_ = static_cast<int>(box.sizes().y() / cell_) + 1;
  std::vector<int32_t> count(static_cast<size_t>(nx_) * ny_ + 1, 0);
  auto cells = [&](const std::array<int32_t, 3>& t, auto&& visit) {
    Eigen::AlignedBox2d b;
    for (int32_t v : t) b.extend(uv_[v]);
    const auto [x0, y0] = cell_of(b.min());
    const auto [x1, y1] = cell_of(b.max());
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) visit(static_cast<size_t>(y) * nx_ + x);
  };
  for (const auto& t : tris) cells(t, [&](size_t c) { ++count[c + 1]; });
  for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
  offset_ = count;
  entries_.resize(count.back());
  for (size_t i = 0; i < tris.size(); ++i) cells(tris[i], [&](size_t c) { entries_[count[c]++] = static_cast<int32_t>(i); });
}

TriangleLocator::Hit TriangleLocator::locate(const Eigen::Vector2d& p) const {
  Hit best;
  if (!p.allFinite()) return best;
  double best_d = INFINITY;
  const auto [cx, cy] = cell_of(p);
  for (int ring = 0; ring <= std::max(nx_, ny_); ++ring) {
    // Every triangle nearer than best_d has a cell within this ring, once the ring's inner edge is beyond it.
    if (ring > 0 && (ring - 1) * cell_ > best_d) break;
    // The ring's cells only (its full top and bottom rows, the two end cells of the others), in the grid.
    auto visit = [&](int x, int y) {
      if (x < 0 || x >= nx_) return;
      const size_t c = static_cast<size_t>(y) * nx_ + x;
      for (int32_t k = offset_[c]; k < offset_[c + 1]; ++k) {
        Eigen::Vector3d w(1, 0, 0);
        const double d = distance(p, tris_[entries_[k]], w);
        if (d < best_d) {
          best_d = d;
          best = {entries_[k], w};
        }
      }
    };
    for (int y = std::max(cy - ring, 0); y <= std::min(cy + ring, ny_ - 1); ++y) {
      if (std::abs(y - cy) == ring) {
        for (int x = std::max(cx - ring, 0); x <= std::min(cx + ring, nx_ - 1); ++x) visit(x, y);
      } else {
        visit(cx - ring, y);
        visit(cx + ring, y);
      }
    }
    if (best_d == 0.0) break;
  }
  return best;
}

std::pair<int, int> TriangleLocator::cell_of(const Eigen::Vector2d& p) const {
  // Clamped before the conversion: a point far outside the box must not overflow an int.
  return {static_cast<int>(std::clamp(std::floor((p.x() - lo_.x()) / cell_), 0.0, double(nx_ - 1))),
          static_cast<int>(std::clamp(std::floor((p.y() - lo_.y()) / cell_), 0.0, double(ny_ - 1)))};
}

// Distance from p to the triangle (0 inside) and the barycentric weights of its nearest point.
double TriangleLocator::distance(const Eigen::Vector2d& p, const std::array<int32_t, 3>& t, Eigen::Vector3d& w) const {
  const Eigen::Vector2d a = uv_[t[0]], b = uv_[t[1]], c = uv_[t[2]];
  const Eigen::Vector2d e0 = b - a, e1 = c - a, q = p - a;
  const double den = e0.x() * e1.y() - e1.x() * e0.y();
  if (std::abs(den) > 1e-300) {
    const double wb = (q.x() * e1.y() - e1.x() * q.y()) / den, wc = (e0.x() * q.y() - q.x() * e0.y()) / den;
    if (wb >= 0 && wc >= 0 && wb + wc <= 1) {
      w = {1 - wb - wc, wb, wc};
      return 0.0;
    }
  }
  double best = INFINITY;
  for (int e = 0; e < 3; ++e) {
    const Eigen::Vector2d s = uv_[t[e]], d = uv_[t[(e + 1) % 3]] - s;
    const double len2 = d.squaredNorm();
    const double u = len2 > 0 ? std::clamp((p - s).dot(d) / len2, 0.0, 1.0) : 0.0;
    const double dist = (s + u * d - p).norm();
    if (dist < best) {
      best = dist;
      w.setZero();
      w[e] = 1 - u;
      w[(e + 1) % 3] = u;
    }
  }
  return best;
}

}  // namespace plushie
