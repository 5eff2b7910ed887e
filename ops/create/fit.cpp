// The fit (docs/ops/create.md, steps 6 and 7). After each equilibrium: measure how far the simulated rim
// is from the stroke, decide whether to stop, and work out the move the outline asks for; apply_move.cpp
// applies it to the patch.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ops/create/create.hpp"
#include "ops/create/create_detail.hpp"

namespace plushie::ops {

namespace {

// Outward unit normal of a counter-clockwise closed outline at vertex k.
Eigen::Vector2d outward_normal(const std::vector<Eigen::Vector2d>& loop, size_t k) {
  const size_t n = loop.size();
  const Eigen::Vector2d t = loop[(k + 1) % n] - loop[(k + n - 1) % n];
  Eigen::Vector2d nrm(t.y(), -t.x());
  const double l = nrm.norm();
  return l > 0 ? Eigen::Vector2d(nrm / l) : Eigen::Vector2d(0, 0);
}

}  // namespace

FitStatus CreateOperation::fit(Model& model) {
  FitStatus st = fit_step(model);
  // The mesh itself is moved only once, at the end, so the solver's warm start stays in its own frame.
  if (st.done) apply_alignment(model);
  return st;
}

FitStatus CreateOperation::fit_step(Model& model) {
  ++iteration_;
  const Polyline2 rim2d = aligned_rim(model);
  std::vector<double> gap;
  FitStatus st = measure_gaps(rim2d, gap);
  add_unreached_stroke(rim2d, st, gap);

  // The coarse level's end, whatever the reason, is where the fine level starts.
  if (coarse_level() && settled_) return refine(model, st);
  if (std::optional<FitStatus> end = decide_end(st)) return *end;

  // Move each outline vertex along its outward normal by its smoothed, damped gap; spread the move over
  // the patch (its uniform part as a scaling), held back where it would break the patch.
  FitMove m;
  m.uv0 = model.pattern.patch(front_id_).all_uv();
  m.outline0.resize(rim_.size());
  for (size_t k = 0; k < rim_.size(); ++k) m.outline0[k] = m.uv0[rim_[k]];
  std::vector<double> step = smooth_gaps(m.outline0, gap);
  damp_oscillations(rim2d, step);
  m.move = outline_move(m.outline0, step);
  split_uniform(m);
  if (std::optional<FitStatus> moved = apply_move(model, m, st)) return *moved;
  // Every move, however small, breaks the patch: mesh the moved outline afresh, or stay with the pattern.
  if (params_.remesh_below > 0 && remesh(model, m.full_outline, m.full_uv)) return st;
  return end_level(st, "the outline cannot move further without crossing itself or folding the patch");
}

Polyline2 CreateOperation::aligned_rim(const Model& model) {
  // The simulation leaves the model free to move as a rigid body (and changing the pattern nudges it);
  // compare shapes after a rigid fit of the rim to the stroke in the view plane.
  Polyline2 rim2d(rim_.size());
  for (size_t k = 0; k < rim_.size(); ++k) {
    const int32_t v = rim_[k];
    rim2d[k] = view_.to_view(model.world(v)).head<2>();
  }
  align_rigidly(rim2d);
  return rim2d;
}

FitStatus CreateOperation::measure_gaps(const Polyline2& rim2d, std::vector<double>& gap) {
  // Gap between each simulated rim vertex (seen in the view) and the stroke: > 0 inside (grow). These are
  // the fit's error; the largest marks where the model stays farthest from the stroke.
  gap.assign(rim_.size(), 0.0);
  FitStatus st;
  for (size_t k = 0; k < rim_.size(); ++k) {
    gap[k] = target_->signed_distance(rim2d[k]);
    st.error_mean += std::abs(gap[k]);
    if (std::abs(gap[k]) > st.error_max) {
      st.error_max = std::abs(gap[k]);
      worst_point_ = rim2d[k];
    }
  }
  st.error_mean /= static_cast<double>(rim_.size());
  return st;
}

void CreateOperation::add_unreached_stroke(const Polyline2& rim2d, FitStatus& st, std::vector<double>& gap) {
  // The rim may lie on the stroke everywhere and still leave part of it unreached (the tip of a narrow
  // part or spike): the largest gap is taken both ways. A rim point's own gap, to the nearest stroke,
  // misses that: at the short end of a narrow tail the stroke's sides are half its width away, its tip
  // centimetres. So the rim vertex nearest to an unreached stroke point grows by that point's distance.
  const PolygonDistance rim_distance(rim2d);
  const size_t nr = rim2d.size();
  for (const auto& q : target_->polygon()) {
    const auto [edge, c] = rim_distance.closest(q);
    const double d = (c - q).norm();
    if (d > st.error_max) {
      st.error_max = d;
      worst_point_ = q;
    }
    if (rim_distance.inside(q)) continue;
    const size_t a = static_cast<size_t>(edge), b = (a + 1) % nr;
    const size_t k = (rim2d[a] - c).squaredNorm() <= (rim2d[b] - c).squaredNorm() ? a : b;
    gap[k] = std::max(gap[k], d);
  }
}

void CreateOperation::align_rigidly(Polyline2& rim2d) {
  // A few closest-point rigid steps (ICP), starting from the last fit's transform.
  const size_t n = rim2d.size();
  const Polyline2 raw = rim2d;
  for (int step = 0; step < 3; ++step) {
    Polyline2 p(n), q(n);
    Eigen::Vector2d pc(0, 0), qc(0, 0);
    for (size_t k = 0; k < n; ++k) {
      p[k] = align_rot_ * raw[k] + align_shift_;
      q[k] = target_->closest_point(p[k]);
      pc += p[k];
      qc += q[k];
    }
    pc /= static_cast<double>(n);
    qc /= static_cast<double>(n);
    double sdot = 0.0, scross = 0.0;
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d a = p[k] - pc, b = q[k] - qc;
      sdot += a.dot(b);
      scross += a.x() * b.y() - a.y() * b.x();
    }
    const double angle = std::atan2(scross, sdot);
    Eigen::Matrix2d rot;
    rot << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
    // p' = rot (p - pc) + qc, composed onto the current transform.
    align_rot_ = rot * align_rot_;
    align_shift_ = rot * (align_shift_ - pc) + qc;
  }
  for (size_t k = 0; k < n; ++k) rim2d[k] = align_rot_ * raw[k] + align_shift_;
}

void CreateOperation::apply_alignment(Model& model) const {
  for (int32_t v = 0; v < model.mesh.num_vertices(); ++v) {
    const Eigen::Vector3d w = view_.to_view(model.world(v));
    const Eigen::Vector2d xy = align_rot_ * w.head<2>() + align_shift_;
    model.set_world(v, view_.to_world(xy.x(), xy.y(), w.z()));
  }
}

bool CreateOperation::coarse_level() const { return pattern_edge_ > fine_pattern_edge_ * (1.0 + 1e-9); }

FitStatus CreateOperation::end_level(FitStatus st, const std::string& why) {
  if (!coarse_level()) return finish(st, why);
  // At the coarse level's end, the fine mesh is made while the coarse shape settles (the fine level then
  // starts nearer its equilibrium): this step leaves the model as it is.
  settled_ = true;
  st.settle = true;
  return st;
}

std::optional<FitStatus> CreateOperation::decide_end(const FitStatus& st) {
  // Converged within tolerance; stalled (the mean gap has not improved by 2% for a few steps); or out of
  // iterations. Nothing while the fit goes on.
  if (st.error_mean < params_.tolerance_mean * size_ && st.error_max < params_.tolerance_max * size_) return end_level(st, "");
  if (st.error_mean < best_mean_ * 0.98) {
    best_mean_ = st.error_mean;
    since_best_ = 0;
  } else if (++since_best_ >= params_.stall_iterations) {
    return end_level(st, "the fit stopped improving");
  }
  if (iteration_ >= params_.max_iterations) return end_level(st, "the fit reached its iteration limit");
  return std::nullopt;
}

std::vector<double> CreateOperation::smooth_gaps(const std::vector<Eigen::Vector2d>& outline0,
                                                 const std::vector<double>& gap) const {
  // The simulated rim wrinkles where the cloth is compressed; low-pass the gaps along the outline so the
  // pattern follows the stroke, not the wrinkles.
  // Over a length fixed against the model's size, whatever the resolution: n passes of (1/4, 1/2, 1/4)
  // spread a gap over sqrt(n / 2) outline edges. (A fixed count of passes left the gaps of a 200k-vertex
  // bear rough at the scale of its edges, and the fit stalled on folds near its ears.)
  const size_t nr = outline0.size();
  double perimeter0 = 0.0;
  for (size_t k = 0; k < nr; ++k) perimeter0 += (outline0[(k + 1) % nr] - outline0[k]).norm();
  const double spacing = perimeter0 / static_cast<double>(nr);
  const double smoothing = params_.gap_smoothing_length * size_;
  const int passes = std::clamp(static_cast<int>(std::lround(2.0 * smoothing * smoothing / (spacing * spacing))),
                                params_.gap_smoothing_passes, 4000);
  std::vector<double> step = gap;
  for (int pass = 0; pass < passes; ++pass) {
    std::vector<double> next(nr);
    for (size_t k = 0; k < nr; ++k) next[k] = 0.25 * step[(k + nr - 1) % nr] + 0.5 * step[k] + 0.25 * step[(k + 1) % nr];
    step = std::move(next);
  }
  return step;
}

void CreateOperation::damp_oscillations(const Polyline2& rim2d, std::vector<double>& step) {
  // A place whose gap changed sign since the last step was overshot: where the rim answers a move by
  // more than twice as much (cloth folding over), moving by the whole gap swings it from one side of
  // the stroke to the other, further each time. Halve the gain there; let it recover where the sign holds.
  const size_t nr = step.size();
  const double noise = 0.25 * params_.tolerance_mean * size_;  // sign changes of gaps this small mean nothing
  std::vector<double> gain(nr, 1.0);
  if (!last_rim_.empty()) {
    for (size_t k = 0; k < nr; ++k) {
      size_t j = 0;
      double best = INFINITY;
      for (size_t i = 0; i < last_rim_.size(); ++i) {
        const double d = (last_rim_[i] - rim2d[k]).squaredNorm();
        if (d < best) {
          best = d;
          j = i;
        }
      }
      const bool flipped = step[k] * last_step_[j] < 0 && std::abs(step[k]) > noise && std::abs(last_step_[j]) > noise;
      gain[k] = flipped ? 0.5 * last_gain_[j] : std::min(1.0, 1.5 * last_gain_[j]);
    }
  }
  last_rim_ = rim2d;
  last_step_ = step;
  last_gain_ = gain;
  for (size_t k = 0; k < nr; ++k) step[k] *= gain[k];
}

std::vector<Eigen::Vector2d> CreateOperation::outline_move(const std::vector<Eigen::Vector2d>& outline0,
                                                          const std::vector<double>& step) const {
  // Each outline vertex along its outward normal by its step, the moved outline smoothed every few
  // iterations (the paper's Gaussian step).
  const size_t nr = outline0.size();
  std::vector<Eigen::Vector2d> moved(nr), move(nr);
  for (size_t k = 0; k < nr; ++k) moved[k] = outline0[k] + step[k] * outward_normal(outline0, k);
  if (params_.smooth_every > 0 && iteration_ % params_.smooth_every == 0)
    moved = smooth_closed(moved, params_.smooth_weight);
  // Keep the outline's vertices spread along it as the mesher placed them: moves along converging
  // normals (in concave parts) would otherwise bunch them up into ever shorter edges.
  moved = redistribute_closed(moved, rim_spacing_);
  for (size_t k = 0; k < nr; ++k) move[k] = moved[k] - outline0[k];
  return move;
}

void CreateOperation::split_uniform(FitMove& m) {
  // The uniform part of the move (growth about the outline's centroid, by least squares) scales the whole
  // patch; only the rest is spread over the interior by the relaxation. A pillow's first step is mostly
  // this growth (its silhouette is about 0.76 x its pattern), and the stuffed shape of a scaled pattern is
  // the scaled shape, so the solver then restarts next to its new equilibrium.
  const size_t nr = m.outline0.size();
  m.base.resize(m.uv0.size());
  Eigen::Vector2d centre(0, 0);
  for (const auto& o : m.outline0) centre += o;
  centre /= static_cast<double>(nr);
  double num = 0.0, den = 0.0;
  for (size_t k = 0; k < nr; ++k) {
    num += m.move[k].dot(m.outline0[k] - centre);
    den += (m.outline0[k] - centre).squaredNorm();
  }
  const double asked = den > 0 ? std::clamp(1.0 + num / den, 0.5, 2.0) : 1.0;
  // The silhouette follows the uniform part only in part (a pillow's by about 0.76): the first step shows
  // how much (the growth it asked for, against what the second still asks), and the second asks that
  // much more, at most 1 / 0.6 x, and not after an overshoot. Only once per level (the fine level after
  // a coarse one asks little growth): later steps are dominated by local parts (ears, fins), where a
  // gain measured on the whole outline overshoots.
  const double rms = std::sqrt(den / static_cast<double>(nr));
  const double demand = (asked - 1.0) * rms;  // mean radial move, cm
  double grow = asked;
  if (iteration_ == 2 && last_uniform_move_ != 0.0 && demand * last_uniform_move_ > 0.0) {
    const double gain = (last_uniform_demand_ - demand) / last_uniform_move_;
    grow = 1.0 + (asked - 1.0) / std::clamp(gain, 0.6, 1.0);
  }
  for (size_t k = 0; k < nr; ++k) m.move[k] += (grow - asked) * (m.outline0[k] - centre);
  last_uniform_demand_ = demand;
  last_uniform_move_ = (grow - 1.0) * rms;
  // The last, local steps are spread over the patch as they are.
  const double patch_growth = std::abs(grow - 1.0) < 0.01 ? 1.0 : grow;
  for (size_t v = 0; v < m.uv0.size(); ++v) m.base[v] = centre + patch_growth * (m.uv0[v] - centre);
  m.scaled = patch_growth != 1.0;
}

}  // namespace plushie::ops
