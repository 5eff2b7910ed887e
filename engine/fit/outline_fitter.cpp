// The outline fitter's measure and decision, and the move it asks for (docs/fitter.md); fit_apply.cpp
// applies the move to the pattern. Reads the model's 3D positions and the run's patch; writes only the
// fitter's own state here. Single-threaded: no result depends on the thread count.
#include "engine/fit/outline_fitter.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "engine/fit/fit_detail.hpp"

namespace plushie::fit {

using detail::outward_normal;

OutlineFitter::OutlineFitter(Polyline2 target, bool closed, View view, FitParams params, double size)
    : target_(std::move(target), closed), view_(view), params_(params), size_(size) {}
OutlineFitter::OutlineFitter(OutlineFitter&&) noexcept = default;
OutlineFitter& OutlineFitter::operator=(OutlineFitter&&) noexcept = default;
OutlineFitter::~OutlineFitter() = default;

void OutlineFitter::set_run(const Model& model, FitRun run) {
  const Patch& patch = model.pattern.patch(run.patch);
  if (run.vertices.size() < (run.closed ? 3u : 2u)) throw std::invalid_argument("OutlineFitter: a run of too few vertices");
  const std::vector<uint8_t> boundary = patch.boundary_flags();
  for (int32_t v : run.vertices)
    if (v < 0 || v >= patch.num_vertices() || !boundary[v])
      throw std::invalid_argument("OutlineFitter: run vertex " + std::to_string(v) + " is not on patch " +
                                  std::to_string(run.patch) + "'s outline");
  run_ = std::move(run);
  const size_t n = run_.vertices.size();
  free_.assign(n, 1);
  if (!run_.closed) free_.front() = free_.back() = 0;  // an open run's ends stay put
  for (int32_t h : run_.held)
    for (size_t k = 0; k < n; ++k)
      if (run_.vertices[k] == h) free_[k] = 0;
  const std::vector<Eigen::Vector2d> uv = patch.all_uv();
  Polyline2 outline;
  for (int32_t v : run_.vertices) outline.push_back(uv[v]);
  run_spacing_ = detail::arc_fractions(outline, run_.closed);
  tri_area0_.clear();
  for (const auto& t : patch.triangles()) tri_area0_.push_back(triangle_area(uv[t[0]], uv[t[1]], uv[t[2]]));
  relaxer_.reset();  // factored when a step first moves this mesh's outline
  partner_relaxers_.clear();
}

void OutlineFitter::start_level() {
  state_.iteration = 0;
  state_.best_mean = INFINITY;
  state_.since_best = 0;
  state_.last_uniform_demand = state_.last_uniform_move = 0.0;
  state_.last_rim.clear();
}

FitStatus OutlineFitter::step(Model& model, const Remesher& remesh) {
  FitStatus st = measure(model);
  if (std::optional<std::string> why = end(st)) {
    st.done = true;
    st.converged = why->empty();
    st.note = *why;
    return st;
  }
  if (std::optional<FitStatus> moved = move(model, st, remesh)) return *moved;
  st.done = true;
  st.note = "the outline cannot move further without crossing itself or folding the patch";
  return st;
}

Polyline2 OutlineFitter::seen_run(const Model& model) {
  // The simulation leaves a free model to move as a rigid body (and changing the pattern nudges it):
  // with nothing held, compare shapes after a rigid fit of the rim to the target in the view plane.
  const Patch& patch = model.pattern.patch(run_.patch);
  Polyline2 rim2d(run_.vertices.size());
  for (size_t k = 0; k < rim2d.size(); ++k)
    rim2d[k] = view_.to_view(model.world(patch.vertex3d(run_.vertices[k]))).head<2>();
  if (params_.align_rigidly && nothing_held()) align_rigidly(rim2d);
  return rim2d;
}

FitStatus OutlineFitter::measure(const Model& model) {
  // Gap between each simulated run vertex (seen in the view) and the target: > 0 inside (grow). The move
  // is worked out from these; the fit's error is taken at the comparison scale (compared()).
  ++state_.iteration;
  rim2d_ = seen_run(model);
  const size_t n = rim2d_.size();
  gap_.assign(n, 0.0);
  for (size_t k = 0; k < n; ++k) gap_[k] = target_.signed_distance(rim2d_[k]);
  compared_ = compared(rim2d_, gap_);
  FitStatus st;
  for (const Eigen::Vector2d& p : compared_) {
    const double d = target_.distance(p);
    st.error_mean += d;
    if (d > st.error_max) {
      st.error_max = d;
      state_.worst_point = p;
    }
  }
  st.error_mean /= static_cast<double>(n);
  if (!params_.two_way) return st;
  // Each way: a rim that lies on the target everywhere may still leave the tip of a narrow notch
  // unreached.
  const PolygonDistance compared_distance(compared_, run_.closed);
  for (const auto& q : target_.polygon()) {
    const double d = compared_distance.distance(q);
    if (d > st.error_max) {
      st.error_max = d;
      state_.worst_point = q;
    }
  }
  add_unreached_target(rim2d_, gap_);
  return st;
}

Polyline2 OutlineFitter::compared(const Polyline2& rim2d, const std::vector<double>& gap) const {
  // The run as the fit judges it: its gaps low-passed along it at compare_smoothing of the size, laid off
  // from the target along the target's normals. A compressed seam crimps in waves a few centimetres long
  // (a sewn toy's and a Mylar balloon's rim do too): the fit should not chase them, and since the gaps
  // are smoothed, not the positions, the rim does not shrink (a plain smoothing of positions made the
  // pattern 1% too large).
  const std::vector<double> smooth = lowpass_along(rim2d, gap, params_.compare_smoothing * size_, run_.closed);
  const Polyline2& target = target_.polygon();
  const size_t nt = target.size();
  Polyline2 out(rim2d.size());
  for (size_t k = 0; k < rim2d.size(); ++k) {
    const auto [e, c] = target_.closest(rim2d[k]);
    const Eigen::Vector2d t = target[(static_cast<size_t>(e) + 1) % nt] - target[static_cast<size_t>(e)];
    const Eigen::Vector2d outward = t.norm() > 0 ? Eigen::Vector2d(t.y(), -t.x()) / t.norm() : Eigen::Vector2d(0, 0);
    out[k] = c - smooth[k] * outward;
  }
  return out;
}

void OutlineFitter::add_unreached_target(const Polyline2& rim2d, std::vector<double>& gap) const {
  // A rim point's own gap, to the nearest target point, misses a part of the target the rim has not
  // reached: at the short end of a narrow tail the target's sides are half its width away, its tip
  // centimetres. So the rim vertex nearest to an unreached target point grows by that point's distance.
  const PolygonDistance rim_distance(rim2d, run_.closed);
  const size_t nr = rim2d.size();
  for (const auto& q : target_.polygon()) {
    if (rim_distance.inside(q)) continue;
    const auto [edge, c] = rim_distance.closest(q);
    const double d = (c - q).norm();
    const size_t a = static_cast<size_t>(edge), b = (a + 1) % nr;
    const size_t k = (rim2d[a] - c).squaredNorm() <= (rim2d[b] - c).squaredNorm() ? a : b;
    gap[k] = std::max(gap[k], d);
  }
}

void OutlineFitter::align_rigidly(Polyline2& rim2d) {
  // A few closest-point rigid steps (ICP), starting from the last step's transform.
  const size_t n = rim2d.size();
  const Polyline2 raw = rim2d;
  Eigen::Matrix2d& rot_total = state_.align_rot;
  Eigen::Vector2d& shift = state_.align_shift;
  for (int step = 0; step < 3; ++step) {
    Polyline2 p(n), q(n);
    Eigen::Vector2d pc(0, 0), qc(0, 0);
    for (size_t k = 0; k < n; ++k) {
      p[k] = rot_total * raw[k] + shift;
      q[k] = target_.closest_point(p[k]);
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
    rot_total = rot * rot_total;
    shift = rot * (shift - pc) + qc;
  }
  for (size_t k = 0; k < n; ++k) rim2d[k] = rot_total * raw[k] + shift;
}

void OutlineFitter::apply_alignment(Model& model) const {
  if (!(params_.align_rigidly && nothing_held())) return;
  for (int32_t v = 0; v < model.mesh.num_vertices(); ++v) {
    const Eigen::Vector3d w = view_.to_view(model.world(v));
    const Eigen::Vector2d xy = state_.align_rot * w.head<2>() + state_.align_shift;
    model.set_world(v, view_.to_world(xy.x(), xy.y(), w.z()));
  }
}

std::optional<std::string> OutlineFitter::end(const FitStatus& st) {
  // Converged within tolerance; stalled (the mean gap has not improved by 2%, and by stall_gain of the
  // size, for a few steps); or out of steps. Nothing while the fit goes on.
  if (st.error_mean < params_.tolerance_mean * size_ && st.error_max < params_.tolerance_max * size_) return std::string();
  if (st.error_mean < std::min(state_.best_mean * 0.98, state_.best_mean - params_.stall_gain * size_)) {
    state_.best_mean = st.error_mean;
    state_.since_best = 0;
  } else if (++state_.since_best >= params_.stall_iterations) {
    return std::string("the fit stopped improving");
  }
  if (state_.iteration >= params_.max_iterations) return std::string("the fit reached its iteration limit");
  return std::nullopt;
}

std::vector<double> OutlineFitter::smooth_gaps(const Polyline2& outline0, const std::vector<double>& gap) const {
  // The simulated rim wrinkles where the cloth is compressed; low-pass the gaps along the outline so the
  // pattern follows the target, not the wrinkles. Over a length fixed against the size, whatever the
  // resolution: n passes of (1/4, 1/2, 1/4) spread a gap over sqrt(n / 2) outline edges. (A fixed count
  // of passes left the gaps of a 200k-vertex bear rough at the scale of its edges, and the fit stalled
  // on folds near its ears.) An open run's ends reflect.
  const size_t nr = outline0.size();
  const double spacing = detail::length_of(outline0, run_.closed) / static_cast<double>(run_.closed ? nr : nr - 1);
  const double smoothing = params_.gap_smoothing_length * size_;
  const int passes = std::clamp(static_cast<int>(std::lround(2.0 * smoothing * smoothing / (spacing * spacing))),
                                params_.gap_smoothing_passes, 4000);
  std::vector<double> step = gap;
  std::vector<double> next(nr);
  for (int pass = 0; pass < passes; ++pass) {
    for (size_t k = 0; k < nr; ++k) {
      const size_t before = run_.closed ? (k + nr - 1) % nr : (k == 0 ? 1 : k - 1);
      const size_t after = run_.closed ? (k + 1) % nr : (k + 1 == nr ? nr - 2 : k + 1);
      next[k] = 0.25 * step[before] + 0.5 * step[k] + 0.25 * step[after];
    }
    std::swap(step, next);
  }
  return step;
}

void OutlineFitter::damp_oscillations(const Polyline2& rim2d, std::vector<double>& step) {
  // A place whose gap changed sign since the last step was overshot: where the rim answers a move by
  // more than twice as much (cloth folding over), moving by the whole gap swings it from one side of
  // the target to the other, further each time. Halve the gain there; let it recover where the sign holds.
  const size_t nr = step.size();
  const double noise = 0.25 * params_.tolerance_mean * size_;  // sign changes of gaps this small mean nothing
  std::vector<double> gain(nr, 1.0);
  FitState& s = state_;
  if (!s.last_rim.empty()) {
    // Each rim vertex's nearest vertex of the last rim: an end of the last rim's edge nearest to it.
    const PolygonDistance last(s.last_rim, run_.closed);
    const size_t nl = s.last_rim.size();
    for (size_t k = 0; k < nr; ++k) {
      const auto [e, c] = last.closest(rim2d[k]);
      const size_t a = static_cast<size_t>(e), b = (a + 1) % nl;
      const size_t j = (s.last_rim[a] - rim2d[k]).squaredNorm() <= (s.last_rim[b] - rim2d[k]).squaredNorm() ? a : b;
      const bool flipped = step[k] * s.last_step[j] < 0 && std::abs(step[k]) > noise && std::abs(s.last_step[j]) > noise;
      gain[k] = flipped ? 0.5 * s.last_gain[j] : std::min(1.0, 1.5 * s.last_gain[j]);
    }
  }
  s.last_rim = rim2d;
  s.last_step = step;
  s.last_gain = gain;
  for (size_t k = 0; k < nr; ++k) step[k] *= gain[k];
}

std::vector<Eigen::Vector2d> OutlineFitter::outline_move(const Polyline2& outline0, const std::vector<double>& step) const {
  // Each run vertex along its outward normal by its step, the moved run smoothed every few steps (the
  // paper's Gaussian step), held vertices where they were.
  const size_t nr = outline0.size();
  Polyline2 moved(nr);
  std::vector<Eigen::Vector2d> move(nr);
  for (size_t k = 0; k < nr; ++k) moved[k] = outline0[k] + step[k] * outward_normal(outline0, k, run_.closed);
  if (params_.smooth_every > 0 && state_.iteration % params_.smooth_every == 0)
    moved = run_.closed ? smooth_closed(moved, params_.smooth_weight) : detail::smooth_open(moved, params_.smooth_weight);
  // Keep the run's vertices spread along it as the mesher placed them: moves along converging normals
  // (in concave parts) would otherwise bunch them up into ever shorter edges.
  moved = run_.closed ? redistribute_closed(moved, run_spacing_) : detail::redistribute_open(moved, run_spacing_);
  for (size_t k = 0; k < nr; ++k) move[k] = free_[k] ? Eigen::Vector2d(moved[k] - outline0[k]) : Eigen::Vector2d(0, 0);
  return move;
}

void OutlineFitter::split_uniform(Move& m) {
  // The uniform part of the move (growth about the outline's centroid, by least squares) scales the whole
  // patch; only the rest is spread over the interior by the relaxation. A pillow's first step is mostly
  // this growth (its silhouette is about 0.76 x its pattern), and the stuffed shape of a scaled pattern is
  // the scaled shape, so the solver then restarts next to its new equilibrium.
  const size_t nr = m.outline0.size();
  m.base = m.uv0;
  m.scaled = false;
  if (!(params_.uniform_growth && nothing_held())) return;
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
  FitState& s = state_;
  if (s.iteration == 2 && s.last_uniform_move != 0.0 && demand * s.last_uniform_move > 0.0) {
    const double gain = (s.last_uniform_demand - demand) / s.last_uniform_move;
    grow = 1.0 + (asked - 1.0) / std::clamp(gain, 0.6, 1.0);
  }
  for (size_t k = 0; k < nr; ++k) m.move[k] += (grow - asked) * (m.outline0[k] - centre);
  s.last_uniform_demand = demand;
  s.last_uniform_move = (grow - 1.0) * rms;
  // The last, local steps are spread over the patch as they are.
  const double patch_growth = std::abs(grow - 1.0) < 0.01 ? 1.0 : grow;
  for (size_t v = 0; v < m.uv0.size(); ++v) m.base[v] = centre + patch_growth * (m.uv0[v] - centre);
  m.scaled = patch_growth != 1.0;
}

std::string OutlineFitter::diagnosis(const FitStatus& st, const std::string& why, double reach, double cloth_edge) const {
  std::ostringstream msg;
  msg.precision(3);
  const Eigen::Vector2d& at = state_.worst_point;
  msg << std::fixed << "the model stays up to " << st.error_max << " cm from the stroke near (" << at.x() << ", "
      << at.y() << ") (" << why << "); ";
  // A tip is rounded by the stuffing (to about the cloth's local half-width), a notch is bridged by it.
  const double r = target_.closed() ? bend_radius(target_.polygon(), at, reach) : -1.0;
  // A part only a few edges wide is the mesh's limit, not the cloth's: its tube has too few triangles
  // around to inflate (a 1 cm tail converges at edge length 0.15, not at 0.3).
  const double width = r > 0 ? part_width(at, 4.0 * cloth_edge) : INFINITY;
  if (width < 4.0 * cloth_edge)
    msg << "the part there is only about " << width << " cm wide, " << std::setprecision(1) << width / cloth_edge
        << " edges of the cloth mesh; set edge_length to about " << std::setprecision(3) << width / 7.0
        << " cm or less, or draw it wider";
  else if (r > 0)
    msg << "the stroke's tip there (radius about " << r << " cm) is sharper than stuffed cloth can be; draw it blunter";
  else
    msg << "sharp concavities need more seams";
  return msg.str();
}

double OutlineFitter::part_width(const Eigen::Vector2d& tip, double reach) const {
  // The largest circle inside the target whose centre is within reach of the tip: inside a part of width
  // w longer than reach its radius is w / 2; in a broad body it is about reach.
  constexpr int kSteps = 24;
  double half = 0.0;
  for (int i = -kSteps; i <= kSteps; ++i)
    for (int j = -kSteps; j <= kSteps; ++j) {
      const Eigen::Vector2d off(reach * i / kSteps, reach * j / kSteps);
      if (off.norm() > reach) continue;
      const Eigen::Vector2d p = tip + off;
      if (target_.inside(p)) half = std::max(half, target_.distance(p));
    }
  return 2.0 * half;
}

}  // namespace plushie::fit
