// Applying a fit step's move to the patch (docs/ops/create.md, step 6): the interior relaxed after the
// outline, the fold check and the attempts that hold the step back, the switch to meshing afresh when
// they leave too little of it, and the step taken into the model.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ops/create/create.hpp"
#include "ops/create/create_detail.hpp"

namespace plushie::ops {

using create_detail::scale_about_centroid;

namespace {

// A step that breaks the patch is held back: first the moves near the trouble are halved, then those
// points held still; a fold far from the outline (the relaxation spreads every move over the patch)
// finally halves all moves.
constexpr int kHalvingAttempts = 6, kFreezingAttempts = 10, kAttempts = 16;

void hold_back(int attempt, const std::vector<uint8_t>& blame, std::vector<double>& scale) {
  for (size_t k = 0; k < scale.size(); ++k) {
    if (attempt + 1 < kHalvingAttempts) {
      if (blame[k]) scale[k] *= 0.5;
    } else if (attempt + 1 < kFreezingAttempts) {
      if (blame[k]) scale[k] = 0.0;
    } else {
      scale[k] *= 0.5;
    }
  }
}

// Blames the outline vertices where the moved outline crosses itself: each crossing edge and two on
// each side of it.
void blame_crossings(const std::vector<Eigen::Vector2d>& outline, std::vector<uint8_t>& blame) {
  const size_t nr = outline.size();
  for (int e : crossing_edges(outline))
    for (int d = -2; d <= 3; ++d) blame[(e + d + nr) % nr] = 1;
}

// Whether the step, held back by `scale`, still applies less than `fraction` of the move asked: then the
// old triangles cannot follow the outline, and meshing it afresh does better.
bool held_back_below(const std::vector<double>& scale, const std::vector<Eigen::Vector2d>& move, double fraction) {
  double applied = 0.0, asked = 0.0;
  for (size_t k = 0; k < move.size(); ++k) {
    applied += scale[k] * move[k].norm();
    asked += move[k].norm();
  }
  return applied < fraction * asked;
}

// The check that a relaxed patch keeps its triangles: none may fold, nor shrink below min_area_ratio of
// its meshed area. It blames the outline vertices of a triangle that fails and those within reach of it,
// found by cells reach wide: the 3 x 3 cells around a place hold every outline point nearer than reach (a
// scan of the whole outline per folded triangle was quadratic).
class FoldCheck {
 public:
  FoldCheck(const std::vector<std::array<int32_t, 3>>& tris, const std::vector<double>& area0, double min_area_ratio,
            const std::vector<Eigen::Vector2d>& uv0, const std::vector<Eigen::Vector2d>& outline0,
            const std::vector<int32_t>& rim, double reach)
      : tris_(tris), area0_(area0), min_area_ratio_(min_area_ratio), uv0_(uv0), outline0_(outline0), reach_(reach) {
    const size_t nr = outline0.size();
    rim_slot_.assign(uv0.size(), -1);
    for (size_t k = 0; k < nr; ++k) rim_slot_[rim[k]] = static_cast<int32_t>(k);
    for (const auto& o : outline0) box_.extend(o);
    cell_ = std::max({reach, box_.sizes().maxCoeff() / 1024.0, 1e-12});
    nx_ = nr > 0 ? static_cast<int>(box_.sizes().x() / cell_) + 1 : 1;
    ny_ = nr > 0 ? static_cast<int>(box_.sizes().y() / cell_) + 1 : 1;
    start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
    points_.resize(nr);
    for (size_t k = 0; k < nr; ++k) {
      const auto [x, y] = cell_of(outline0[k]);
      ++start_[static_cast<size_t>(y) * nx_ + x + 1];
    }
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    std::vector<int32_t> next(start_.begin(), start_.end() - 1);
    for (size_t k = 0; k < nr; ++k) {
      const auto [x, y] = cell_of(outline0[k]);
      points_[next[static_cast<size_t>(y) * nx_ + x]++] = static_cast<int32_t>(k);
    }
  }

  // True when every triangle of uv holds (base: the patch the relaxation started from); otherwise blames.
  bool holds(const std::vector<Eigen::Vector2d>& base, const std::vector<Eigen::Vector2d>& uv,
             std::vector<uint8_t>& blame) const {
    bool ok = true;
    for (const auto& t : tris_) {
      // A triangle just above the floor may still lose 1% per step (else a tiny move next to it blocks
      // every step), so over the 20 iterations a triangle keeps at least about 0.82 x min_area_ratio:
      // rest lengths never degenerate.
      const double a = triangle_area(uv[t[0]], uv[t[1]], uv[t[2]]);
      const double floor = std::min(min_area_ratio_ * area0_[&t - tris_.data()],
                                    0.99 * triangle_area(base[t[0]], base[t[1]], base[t[2]]));
      if (a > 0 && a >= floor) continue;
      ok = false;
      blame_near((uv0_[t[0]] + uv0_[t[1]] + uv0_[t[2]]) / 3.0, blame);
      for (int32_t v : t)
        if (rim_slot_[v] >= 0) blame[rim_slot_[v]] = 1;
    }
    return ok;
  }

 private:
  std::pair<int, int> cell_of(const Eigen::Vector2d& q) const {
    return std::pair{std::clamp(static_cast<int>(std::floor((q.x() - box_.min().x()) / cell_)), 0, nx_ - 1),
                     std::clamp(static_cast<int>(std::floor((q.y() - box_.min().y()) / cell_)), 0, ny_ - 1)};
  }

  // Blames the outline points nearer than reach to c (none for a non-finite place).
  void blame_near(const Eigen::Vector2d& c, std::vector<uint8_t>& blame) const {
    if (!c.allFinite()) return;
    const auto [cx, cy] = cell_of(c);
    for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, ny_ - 1); ++y)
      for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, nx_ - 1); ++x) {
        const size_t cell = static_cast<size_t>(y) * nx_ + x;
        for (int32_t j = start_[cell]; j < start_[cell + 1]; ++j)
          if ((outline0_[points_[j]] - c).norm() < reach_) blame[points_[j]] = 1;
      }
  }

  const std::vector<std::array<int32_t, 3>>& tris_;
  const std::vector<double>& area0_;
  const double min_area_ratio_;
  const std::vector<Eigen::Vector2d>& uv0_;
  const std::vector<Eigen::Vector2d>& outline0_;
  const double reach_;
  std::vector<int32_t> rim_slot_;  // each front vertex's place on the outline, -1 inside
  Eigen::AlignedBox2d box_;        // the outline's bounding box, cut into nx_ x ny_ cells cell_ wide
  double cell_ = 0.0;
  int nx_ = 1, ny_ = 1;
  std::vector<int32_t> start_, points_;  // the outline points by cell: points_[start_[c], start_[c + 1])
};

}  // namespace

std::vector<Eigen::Vector2d> CreateOperation::relaxed(const FitMove& m, const std::vector<Eigen::Vector2d>& outline) const {
  // The outline moved, the interior follows by equation 4 applied to the displacement from base.
  std::vector<Eigen::Vector2d> uv = m.base;
  for (size_t k = 0; k < rim_.size(); ++k) uv[rim_[k]] = outline[k];
  relaxer_->relax(m.base, uv);
  return uv;
}

std::optional<FitStatus> CreateOperation::apply_move(Model& model, FitMove& m, const FitStatus& st) {
  // Tries the move, held back a little more at each attempt where it makes the outline cross itself or
  // breaks a triangle (FoldCheck); the first attempt that keeps the patch is taken, or meshed afresh when
  // it applies too little of the move. Nothing when no attempt keeps the patch.
  const Patch& front = model.pattern.patch(front_id_);
  const size_t nr = rim_.size();
  const auto tris = front.triangles();
  if (!relaxer_) relaxer_.emplace(front.num_vertices(), tris, front.boundary_flags());
  // Outline vertices blamed for a fold this close to it: about 2.3 of the mesh's edges (on the coarse level too).
  const double reach = 3.0 * model.edge_length * pattern_edge_ / fine_pattern_edge_;
  const FoldCheck folds(tris, tri_area0_, params_.min_area_ratio, m.uv0, m.outline0, rim_, reach);
  std::vector<double> scale(nr, 1.0);
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    std::vector<Eigen::Vector2d> outline(nr);
    for (size_t k = 0; k < nr; ++k) outline[k] = m.outline0[k] + scale[k] * m.move[k];
    std::vector<uint8_t> blame(nr, 0);
    blame_crossings(outline, blame);
    const std::vector<Eigen::Vector2d> uv = relaxed(m, outline);
    bool ok = std::find(blame.begin(), blame.end(), 1) == blame.end();
    if (ok) ok = folds.holds(m.base, uv, blame);
    if (attempt == 0 && m.full_outline.empty()) {
      m.full_outline = outline;
      m.full_uv = uv;
    }
    if (ok && params_.remesh_below > 0 && held_back_below(scale, m.move, params_.remesh_below) &&
        remesh(model, m.full_outline, m.full_uv))
      return st;
    if (ok) return commit_step(model, uv, scale, st);
    if (m.scaled) {
      // The move breaks the patch even with its uniform part: try again the plain way, relaxing it all.
      m.scaled = false;
      m.base = m.uv0;
      --attempt;  // once: the plain way gets all its attempts
      continue;
    }
    hold_back(attempt, blame, scale);
  }
  return std::nullopt;
}

FitStatus CreateOperation::commit_step(Model& model, const std::vector<Eigen::Vector2d>& uv,
                                       const std::vector<double>& scale, FitStatus st) {
  // The stuffed shape of a pattern scaled by s is the old shape scaled by s (with the same stress per
  // unit of rho): start the solver from the shape scaled by the pattern's growth, so the first large
  // steps do not re-inflate the cloth from its old size. The back patch stays the front's mirror image,
  // so the seams match.
  Patch& front = model.pattern.patch(front_id_);
  Patch& back = model.pattern.patch(back_id_);
  const double area_before = front.area();
  front.set_all_uv(uv);
  const double growth = std::sqrt(std::abs(front.area() / area_before));
  if (std::isfinite(growth) && std::abs(growth - 1.0) > 1e-3) scale_about_centroid(model.mesh, growth);
  for (int32_t i = 0; i < back.num_vertices(); ++i) back.set_uv(i, mirrored(uv[i]));
  model.update_rest_lengths();
  size_t held = 0;
  for (double sc : scale) held += sc < 0.99;
  if (held > 0) st.note = std::to_string(held) + " outline points moved less than asked, to keep the patch simple";
  return st;
}

}  // namespace plushie::ops
