// From patches to printable pieces: sewing and cut lines, seam numbers, notches, darts, grain line, opening.
#include <algorithm>
#include <cmath>
#include <functional>

#include "engine/print/print.hpp"

namespace plushie::print {

namespace {

// Point and unit tangent at arc length t along an open polyline.
std::pair<Eigen::Vector2d, Eigen::Vector2d> point_at(const Polyline2& path, const std::vector<double>& at, double t) {
  size_t k = 1;
  while (k + 1 < path.size() && at[k] < t) ++k;
  const double seg = at[k] - at[k - 1];
  const double f = seg > 0 ? std::clamp((t - at[k - 1]) / seg, 0.0, 1.0) : 0.0;
  Eigen::Vector2d dir = path[k] - path[k - 1];
  if (dir.norm() > 0) dir.normalize();
  return {path[k - 1] + f * (path[k] - path[k - 1]), dir};
}

// The part of an open polyline between arc lengths t0 < t1.
Polyline2 sub_path(const Polyline2& path, const std::vector<double>& at, double t0, double t1) {
  Polyline2 out{point_at(path, at, t0).first};
  for (size_t i = 0; i < path.size(); ++i)
    if (at[i] > t0 && at[i] < t1) out.push_back(path[i]);
  out.push_back(point_at(path, at, t1).first);
  return out;
}

struct Inside {
  const std::vector<Polyline2>& loops;  // outer first, then holes
  bool operator()(const Eigen::Vector2d& p) const {
    if (loops.empty() || !point_in_polygon(p, loops[0])) return false;
    for (size_t h = 1; h < loops.size(); ++h)
      if (point_in_polygon(p, loops[h])) return false;
    return true;
  }
};

}  // namespace

std::optional<Eigen::Vector2d> roomiest_point(const std::vector<Polyline2>& loops,
                                              const std::function<double(const Eigen::Vector2d&)>& room, double least) {
  const Inside inside{loops};
  const Eigen::AlignedBox2d box = bounding_box(loops[0]);
  std::optional<Eigen::Vector2d> best;
  double best_d = least;
  const int n = 40;  // a grid of 41 x 41 points over the outline's box
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const Eigen::Vector2d p = box.min() + Eigen::Vector2d(i, j).cwiseProduct(box.sizes()) / n;
      if (!inside(p)) continue;
      double d = room ? room(p) : INFINITY;
      if (d <= best_d) continue;
      for (const auto& loop : loops) d = std::min(d, distance_to_polygon(p, loop));
      if (d > best_d) {
        best_d = d;
        best = p;
      }
    }
  return best;
}

Eigen::AlignedBox2d Piece::cut_box() const {
  Eigen::AlignedBox2d box;
  for (const auto& loop : cut)
    for (const auto& p : loop) box.extend(p);
  return box;
}

std::vector<Piece> build_pieces(const Pattern& pattern, const SewingPlan& plan, const PrintOptions& options,
                                const std::vector<Mark>& marks) {
  std::vector<Piece> pieces;
  for (const auto& patch : pattern.patches) {
    if (patch.num_vertices() == 0) continue;
    Piece pc;
    pc.patch_id = patch.id;
    pc.name = patch.name;
    for (const auto& loop : patch.boundary_loops()) {
      Polyline2 l;
      for (int32_t v : loop) l.push_back(patch.uv(v));
      pc.sewing.push_back(std::move(l));
    }
    pc.cut = options.allowance > 0 ? offset_loops(pc.sewing, options.allowance) : pc.sewing;
    const Inside inside{pc.sewing};
    pc.label_at = roomiest_point(pc.sewing).value_or(bounding_box(pc.sewing[0]).center());

    // Grain line: along v through the label point, most of the way across the piece there.
    double lo = 0, hi = 0;
    const double step = 0.05 * bounding_box(pc.sewing[0]).sizes().maxCoeff();
    while (lo < 1e3 && inside(pc.label_at - Eigen::Vector2d(0, lo + step))) lo += step;
    while (hi < 1e3 && inside(pc.label_at + Eigen::Vector2d(0, hi + step))) hi += step;
    // Beside the label's text (about 5 cm wide), not through it.
    const double x_shift = std::min(3.5, 0.3 * bounding_box(pc.sewing[0]).sizes().x());
    pc.grain = {pc.label_at + Eigen::Vector2d(-x_shift, -0.7 * lo), pc.label_at + Eigen::Vector2d(-x_shift, 0.7 * hi)};
    if (!inside(pc.grain[0]) || !inside(pc.grain[1]))
      pc.grain = {pc.label_at - Eigen::Vector2d(0, 0.7 * lo), pc.label_at + Eigen::Vector2d(0, 0.7 * hi)};
    pieces.push_back(std::move(pc));
  }
  auto piece_of = [&](int32_t patch) -> Piece* {
    for (auto& p : pieces)
      if (p.patch_id == patch) return &p;
    return nullptr;
  };

  for (const auto& seam : pattern.seams) {
    // Both sides get the same number of notches at the same fractions of their lengths, so that the
    // notches meet when the sides are pinned together.
    const double mean = 0.5 * (pattern.side_length(seam.sides[0]) + pattern.side_length(seam.sides[1]));
    const int notches = std::max(1, static_cast<int>(std::floor(mean / options.notch_spacing)));
    for (int s = 0; s < 2; ++s) {
      const SeamSide& side = seam.sides[s];
      Piece* pc = piece_of(side.patch);
      if (!pc || side.vertices.size() < 2) continue;
      const Patch& patch = pattern.patch(side.patch);
      const Inside inside{pc->sewing};
      SideMark m;
      m.seam_id = seam.id;
      m.side = s;
      m.kind = seam.kind;
      for (int32_t v : side.vertices) m.path.push_back(patch.uv(v));
      const std::vector<double> at = cumulative_lengths(m.path);
      m.length = at.back();
      auto outward_at = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& t) {
        Eigen::Vector2d n(t.y(), -t.x());
        const double probe = std::max(1e-3, 0.02 * options.allowance + 1e-3);
        if (inside(p + probe * n)) n = -n;
        return n;
      };
      for (int k = 1; k <= notches; ++k) {
        const double arc = m.length * k / (notches + 1);
        const auto [p, t] = point_at(m.path, at, arc);
        m.notch_arc.push_back(arc);
        m.notches.push_back({p, outward_at(p, t)});
      }
      {
        const auto [p, t] = point_at(m.path, at, 0.5 * m.length);
        const Eigen::Vector2d in = -outward_at(p, t);
        m.label_at = inside(p + 0.9 * in) ? Eigen::Vector2d(p + 0.9 * in) : Eigen::Vector2d(p + 0.3 * in);
      }
      if (seam.id == plan.opening_seam)
        pc->openings.push_back(sub_path(m.path, at, plan.opening[0] * m.length, plan.opening[1] * m.length));
      pc->sides.push_back(std::move(m));
    }
    if (seam.kind == SeamKind::Dart) {
      // The tip is where the two legs meet: the closest pair of their ends.
      const Patch& patch = pattern.patch(seam.sides[0].patch);
      const auto& a = seam.sides[0].vertices;
      const auto& b = seam.sides[1].vertices;
      if (a.empty() || b.empty()) continue;
      Eigen::Vector2d tip = patch.uv(a.front());
      double best = INFINITY;
      for (int32_t u : {a.front(), a.back()})
        for (int32_t w : {b.front(), b.back()}) {
          const double d = (patch.uv(u) - patch.uv(w)).norm();
          if (d < best) {
            best = d;
            tip = 0.5 * (patch.uv(u) + patch.uv(w));
          }
        }
      if (Piece* pc = piece_of(patch.id)) pc->dart_tips.push_back(tip);
    }
  }
  for (const Mark& m : marks)
    if (Piece* pc = piece_of(m.patch)) pc->marks.push_back({m.part, m.points});
  return pieces;
}

}  // namespace plushie::print
