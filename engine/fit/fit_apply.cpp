// Applying a fit step's move to the pattern (docs/fitter.md): the interior relaxed after the run, the
// fold check and the tries that hold the step back, the switch to meshing afresh when they leave too
// little of it, and the step taken into the model with the seam partners following. Reads and writes the
// run's patch's uv, its seam partners' uv, the rest lengths, and (uniform growth) the 3D positions.
// Single-threaded apart from CHOLMOD's own solves, whose results do not depend on the thread count.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/fit/fit_detail.hpp"
#include "engine/fit/outline_fitter.hpp"
#include "engine/surgery/two_sided.hpp"

namespace plushie::fit {

namespace {

// A step that breaks the patch is held back: first the moves near the trouble are halved, then those
// points held still; a fold far from the run (the relaxation spreads every move over the patch) finally
// halves all moves.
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

// Blames the run vertices where the moved run crosses itself: each crossing edge and two on each side.
void blame_crossings(const Polyline2& outline, bool closed, std::vector<uint8_t>& blame) {
  const int nr = static_cast<int>(outline.size());
  if (nr == 0 || blame.size() != outline.size()) return;
  auto blame_edge = [&](int e) {
    for (int d = -2; d <= 3; ++d) {
      const int k = closed ? ((e + d) % nr + nr) % nr : std::clamp(e + d, 0, nr - 1);
      if (k >= 0 && k < nr) blame[static_cast<size_t>(k)] = 1;
    }
  };
  if (closed) {
    for (int e : crossing_edges(outline)) blame_edge(e);
  } else {
    for (const auto& [a, b] : self_intersections(outline, false)) {
      blame_edge(a);
      blame_edge(b);
    }
  }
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

// Each boundary vertex's outward unit normal in its patch (the boundary loops run with the inside on
// their left); zero inside.
std::vector<Eigen::Vector2d> boundary_normals(const Patch& patch, const std::vector<Eigen::Vector2d>& uv) {
  std::vector<Eigen::Vector2d> normal(uv.size(), Eigen::Vector2d(0, 0));
  for (const auto& loop : patch.boundary_loops()) {
    const size_t n = loop.size();
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d t = uv[loop[(k + 1) % n]] - uv[loop[(k + n - 1) % n]];
      const double l = t.norm();
      if (l > 0) normal[loop[k]] = Eigen::Vector2d(t.y(), -t.x()) / l;
    }
  }
  return normal;
}

// The frame of a seam side at its i-th vertex: the unit direction along the seam (in sewing order) and
// the unit perpendicular on the patch's outside.
std::pair<Eigen::Vector2d, Eigen::Vector2d> seam_frame(const SeamSide& side, size_t i, const std::vector<Eigen::Vector2d>& uv,
                                                       const Eigen::Vector2d& outward) {
  const size_t m = side.vertices.size();
  Eigen::Vector2d along = uv[side.vertices[std::min(i + 1, m - 1)]] - uv[side.vertices[i == 0 ? 0 : i - 1]];
  const double l = along.norm();
  along = l > 0 ? Eigen::Vector2d(along / l) : Eigen::Vector2d(1, 0);
  Eigen::Vector2d across(along.y(), -along.x());
  if (across.dot(outward) < 0) across = -across;
  return {along, across};
}

}  // namespace

void scale_about_centroid(SimMesh& m, double s) {
  double c[3] = {0, 0, 0};
  const int32_t n = m.num_vertices();
  for (int32_t v = 0; v < n; ++v) {
    c[0] += m.x[v];
    c[1] += m.y[v];
    c[2] += m.z[v];
  }
  for (double& ci : c) ci /= std::max(1, n);
  for (int32_t v = 0; v < n; ++v) {
    m.x[v] = static_cast<float>(c[0] + s * (m.x[v] - c[0]));
    m.y[v] = static_cast<float>(c[1] + s * (m.y[v] - c[1]));
    m.z[v] = static_cast<float>(c[2] + s * (m.z[v] - c[2]));
  }
}

// The check that a relaxed patch keeps its triangles: none may fold, nor shrink below min_area_ratio of
// its meshed area. It blames the run vertices of a triangle that fails and those within reach of it,
// found by cells reach wide: the 3 x 3 cells around a place hold every run point nearer than reach (a scan
// of the whole run per folded triangle was quadratic).
class OutlineFitter::FoldCheck {
 public:
  FoldCheck(const std::vector<std::array<int32_t, 3>>& tris, const std::vector<double>& area0, double min_area_ratio,
            const std::vector<Eigen::Vector2d>& uv0, const Polyline2& outline0, const std::vector<int32_t>& run,
            double reach)
      : tris_(tris), area0_(area0), min_area_ratio_(min_area_ratio), uv0_(uv0), outline0_(outline0), reach_(reach) {
    const size_t nr = outline0.size();
    run_slot_.assign(uv0.size(), -1);
    for (size_t k = 0; k < nr; ++k) run_slot_[run[k]] = static_cast<int32_t>(k);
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
      // every step), so over 20 steps a triangle keeps at least about 0.82 x min_area_ratio: rest lengths
      // never degenerate.
      const double a = triangle_area(uv[t[0]], uv[t[1]], uv[t[2]]);
      const double floor = std::min(min_area_ratio_ * area0_[&t - tris_.data()],
                                    0.99 * triangle_area(base[t[0]], base[t[1]], base[t[2]]));
      if (a > 0 && a >= floor) continue;
      ok = false;
      blame_near((uv0_[t[0]] + uv0_[t[1]] + uv0_[t[2]]) / 3.0, blame);
      for (int32_t v : t)
        if (run_slot_[v] >= 0) blame[run_slot_[v]] = 1;
    }
    return ok;
  }

 private:
  std::pair<int, int> cell_of(const Eigen::Vector2d& q) const {
    return std::pair{std::clamp(static_cast<int>(std::floor((q.x() - box_.min().x()) / cell_)), 0, nx_ - 1),
                     std::clamp(static_cast<int>(std::floor((q.y() - box_.min().y()) / cell_)), 0, ny_ - 1)};
  }

  // Blames the run points nearer than reach to c (none for a non-finite place).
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
  const Polyline2& outline0_;
  const double reach_;
  std::vector<int32_t> run_slot_;  // each patch vertex's place on the run, -1 elsewhere
  Eigen::AlignedBox2d box_;        // the run's bounding box, cut into nx_ x ny_ cells cell_ wide
  double cell_ = 0.0;
  int nx_ = 1, ny_ = 1;
  std::vector<int32_t> start_, points_;  // the run points by cell: points_[start_[c], start_[c + 1])
};

std::optional<FitStatus> OutlineFitter::move(Model& model, const FitStatus& st, const Remesher& remesh) {
  // Move each run vertex along its outward normal by its smoothed, damped gap; spread the move over the
  // patch (its uniform part as a scaling), held back where it would break the patch.
  Move m;
  const Patch& patch = model.pattern.patch(run_.patch);
  m.uv0 = patch.all_uv();
  const size_t nr = run_.vertices.size();
  m.outline0.resize(nr);
  for (size_t k = 0; k < nr; ++k) m.outline0[k] = m.uv0[run_.vertices[k]];
  std::vector<double> step = smooth_gaps(m.outline0, gap_);
  for (size_t k = 0; k < nr; ++k)
    if (!free_[k]) step[k] = 0.0;
  damp_oscillations(rim2d_, step);
  m.move = outline_move(m.outline0, step);
  split_uniform(m);

  // Tries the move, held back a little more at each try where it makes the run cross itself or breaks a
  // triangle (FoldCheck); the first try that keeps the patch is taken, or meshed afresh when it applies
  // too little of the move. Nothing when no try keeps the patch.
  const auto tris = patch.triangles();
  if (!relaxer_) relaxer_.emplace(patch.num_vertices(), tris, patch.boundary_flags());
  double reach = run_.fold_reach;
  if (!(reach > 0)) reach = 2.3 * detail::length_of(m.outline0, run_.closed) / static_cast<double>(run_.closed ? nr : nr - 1);
  const FoldCheck folds(tris, tri_area0_, params_.min_area_ratio, m.uv0, m.outline0, run_.vertices, reach);
  std::vector<double> scale(nr, 1.0);
  const bool can_remesh = remesh && params_.remesh_below > 0;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    Polyline2 outline(nr);
    for (size_t k = 0; k < nr; ++k) outline[k] = m.outline0[k] + scale[k] * m.move[k];
    std::vector<uint8_t> blame(nr, 0);
    blame_crossings(outline, run_.closed, blame);
    const std::vector<Eigen::Vector2d> uv = relaxed(m, outline);
    bool ok = std::find(blame.begin(), blame.end(), 1) == blame.end();
    if (ok) ok = folds.holds(m.base, uv, blame);
    if (attempt == 0 && m.full_outline.empty()) {
      m.full_outline = outline;
      m.full_uv = uv;
    }
    if (ok && can_remesh && held_back_below(scale, m.move, params_.remesh_below) && remesh(model, m.full_outline, m.full_uv))
      return st;
    if (ok) return commit(model, m, uv, scale, st);
    if (m.scaled) {
      // The move breaks the patch even with its uniform part: try again the plain way, relaxing it all.
      m.scaled = false;
      m.base = m.uv0;
      --attempt;  // once: the plain way gets all its tries
      continue;
    }
    for (size_t k = 0; k < nr; ++k)
      if (!free_[k]) blame[k] = 0;
    hold_back(attempt, blame, scale);
  }
  // Every move, however small, breaks the patch: mesh the moved run afresh, or stay with the pattern.
  if (can_remesh && remesh(model, m.full_outline, m.full_uv)) return st;
  return std::nullopt;
}

std::vector<Eigen::Vector2d> OutlineFitter::relaxed(const Move& m, const Polyline2& outline) const {
  // The run moved, the interior follows by equation 4 applied to the displacement from base; every other
  // boundary vertex stays where base has it.
  std::vector<Eigen::Vector2d> uv = m.base;
  for (size_t k = 0; k < run_.vertices.size(); ++k) uv[run_.vertices[k]] = outline[k];
  relaxer_->relax(m.base, uv);
  return uv;
}

FitStatus OutlineFitter::commit(Model& model, const Move& m, const std::vector<Eigen::Vector2d>& uv,
                                const std::vector<double>& scale, FitStatus st) {
  // With uniform growth, the stuffed shape of a pattern scaled by s is the old shape scaled by s (with
  // the same stress per unit of rho): start the solver from the shape scaled by the pattern's growth, so
  // the first large steps do not re-inflate the cloth from its old size.
  Patch& patch = model.pattern.patch(run_.patch);
  const double area_before = patch.area();
  patch.set_all_uv(uv);
  if (params_.uniform_growth && nothing_held()) {
    const double growth = std::sqrt(std::abs(patch.area() / area_before));
    if (std::isfinite(growth) && std::abs(growth - 1.0) > 1e-3) scale_about_centroid(model.mesh, growth);
  }
  if (run_.mirror_patch >= 0) {
    Patch& mirror = model.pattern.patch(run_.mirror_patch);
    for (int32_t i = 0; i < mirror.num_vertices(); ++i) mirror.set_uv(i, mirrored(uv[i]));
  }
  follow_partners(model, m.uv0, uv);
  model.update_rest_lengths();
  size_t held = 0;
  for (size_t k = 0; k < scale.size(); ++k) held += free_[k] && scale[k] < 0.99;
  if (held > 0) st.note = std::to_string(held) + " outline points moved less than asked, to keep the patch simple";
  return st;
}

void OutlineFitter::follow_partners(Model& model, const std::vector<Eigen::Vector2d>& uv0,
                                    const std::vector<Eigen::Vector2d>& uv) {
  // Each moved vertex's seam partner on another patch (not the mirror, which follows exactly) moves by
  // the same displacement in its own side's frame: as far along the seam and as far out. Both sides of a
  // seam then keep equal lengths where they were congruent; the partner patch's interior is relaxed after
  // its moved boundary. A partner reached by two seams (a corner) takes the mean.
  Pattern& pattern = model.pattern;
  const std::vector<Eigen::Vector2d> normal0 = boundary_normals(pattern.patch(run_.patch), uv0);
  std::map<int32_t, std::map<int32_t, std::pair<Eigen::Vector2d, int>>> moves;  // patch -> vertex -> (sum, count)
  std::map<int32_t, std::vector<Eigen::Vector2d>> partner_uv;
  for (const Seam& seam : pattern.seams)
    for (int s = 0; s < 2; ++s) {
      const SeamSide& mine = seam.sides[s];
      const SeamSide& theirs = seam.sides[1 - s];
      if (mine.patch != run_.patch || theirs.patch == run_.mirror_patch || theirs.patch == run_.patch) continue;
      if (std::find(run_.still_partners.begin(), run_.still_partners.end(), theirs.patch) != run_.still_partners.end()) continue;
      if (!partner_uv.count(theirs.patch)) partner_uv[theirs.patch] = pattern.patch(theirs.patch).all_uv();
      const std::vector<Eigen::Vector2d>& their_uv = partner_uv[theirs.patch];
      std::vector<Eigen::Vector2d> their_normal;
      for (size_t i = 0; i < mine.vertices.size(); ++i) {
        const int32_t v = mine.vertices[i];
        const Eigen::Vector2d d = uv[v] - uv0[v];
        if (d.squaredNorm() == 0.0) continue;
        if (their_normal.empty()) their_normal = boundary_normals(pattern.patch(theirs.patch), their_uv);
        const auto [along, across] = seam_frame(mine, i, uv0, normal0[v]);
        const int32_t p = theirs.vertices[i];
        const auto [their_along, their_across] = seam_frame(theirs, i, their_uv, their_normal[p]);
        auto& per_patch = moves[theirs.patch];
        auto slot_at = per_patch.find(p);
        if (slot_at == per_patch.end()) slot_at = per_patch.emplace(p, std::pair{Eigen::Vector2d(0, 0), 0}).first;
        auto& slot = slot_at->second;  // Eigen's vectors start uninitialized: never default-made
        slot.first += d.dot(along) * their_along + d.dot(across) * their_across;
        ++slot.second;
      }
    }
  for (auto& [id, vertex_moves] : moves) {
    Patch& partner = pattern.patch(id);
    std::vector<Eigen::Vector2d>& before = partner_uv[id];
    std::vector<Eigen::Vector2d> after = before;
    for (const auto& [v, sum_count] : vertex_moves) after[v] = before[v] + sum_count.first / sum_count.second;
    auto it = partner_relaxers_.find(id);
    if (it == partner_relaxers_.end())
      it = partner_relaxers_.emplace(id, LaplacianRelaxer(partner.num_vertices(), partner.triangles(), partner.boundary_flags())).first;
    it->second.relax(before, after);
    partner.set_all_uv(after);
  }
}

}  // namespace plushie::fit
