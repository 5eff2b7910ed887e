#include "ops/create/create.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/geom/mesher.hpp"
#include "engine/geom/outline_repair.hpp"
#include "engine/geom/surface_smoothing.hpp"
#include "engine/geom/triangle_locator.hpp"
#include "engine/op/params.hpp"
#include "engine/surgery/two_sided.hpp"

namespace plushie::ops {

namespace {

double median_spacing(const Polyline2& pts) {
  std::vector<double> d;
  for (size_t i = 1; i < pts.size(); ++i) d.push_back((pts[i] - pts[i - 1]).norm());
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

// Outward unit normal of a counter-clockwise closed outline at vertex k.
Eigen::Vector2d outward_normal(const std::vector<Eigen::Vector2d>& loop, size_t k) {
  const size_t n = loop.size();
  const Eigen::Vector2d t = loop[(k + 1) % n] - loop[(k + n - 1) % n];
  Eigen::Vector2d nrm(t.y(), -t.x());
  const double l = nrm.norm();
  return l > 0 ? Eigen::Vector2d(nrm / l) : Eigen::Vector2d(0, 0);
}

Eigen::Vector2d mirrored(const Eigen::Vector2d& p) { return {-p.x(), p.y()}; }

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

Polyline2 remove_stray_samples(Polyline2 pts) {
  for (bool changed = true; changed && pts.size() > 3;) {
    changed = false;
    const double spacing = median_spacing(pts);
    for (size_t i = 1; i + 1 < pts.size(); ++i) {
      const double out = (pts[i] - pts[i - 1]).norm(), back = (pts[i + 1] - pts[i]).norm();
      if (std::min(out, back) > 10.0 * spacing && (pts[i + 1] - pts[i - 1]).norm() < 0.25 * std::min(out, back)) {
        pts.erase(pts.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        break;
      }
    }
  }
  return pts;
}

// Vertices of a pillow (front and back) meshed at edge length `edge` over a region of `area`: an
// equilateral mesh of edge h has about 2 A / (sqrt(3) h^2) vertices per patch.
double pillow_vertex_estimate(double area, double edge) { return 4.0 * area / (std::sqrt(3.0) * edge * edge); }

// The most vertices the mesher may make for one patch: well above the estimate (it refines near the
// outline and at narrow parts), never above the engine's limit.
size_t mesher_budget(double area, double edge, size_t outline_points) {
  return static_cast<size_t>(std::min<double>(params::kMaxVertices, 4.0 * pillow_vertex_estimate(area, edge) +
                                                                         4.0 * static_cast<double>(outline_points) + 1000));
}

// "(x, y)" in cm, for messages about a place on the stroke.
std::string format_point(const Eigen::Vector2d& p) {
  std::ostringstream s;
  s.precision(2);
  s << std::fixed << "(" << p.x() << ", " << p.y() << ")";
  return s.str();
}

}  // namespace

Polyline2 prepare_silhouette(const Polyline2& raw) {
  if (raw.size() < 3) throw InputError("the stroke has fewer than three points");
  const double size = bounding_box(raw).diagonal().norm();
  if (!(size > 1e-2)) throw InputError("the stroke is too small (under 0.1 mm across) to enclose a shape");
  Polyline2 pts = remove_duplicates(raw, 1e-9 * size, false);
  if (pts.size() < 3) throw InputError("the stroke has fewer than three distinct points");

  // A tablet may drop a stray sample far off the line: a spike out and straight back. Such a sample is
  // much farther from both neighbours than the stroke's spacing while they sit close together.
  pts = remove_stray_samples(pts);
  if (pts.size() < 3) throw InputError("the stroke has fewer than three distinct points");

  // A stroke along one line (drawn back and forth over itself) crosses itself everywhere; say what it is.
  {
    Eigen::Vector2d mean(0, 0);
    for (const auto& p : pts) mean += p;
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    const Eigen::Vector2d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues();
    if (!(spread(0) > 1e-6 * spread(1))) throw InputError("the stroke is a line: it encloses almost no area");
  }

  // A wobbling pen draws small loops: cut out those shorter than 2% of the stroke.
  pts = remove_small_loops(pts, 0.02 * open_length(pts), false);

  // A hand often overshoots: the end crosses the beginning. Keep the loop between the crossing points
  // when the crossing lies near both ends.
  const double length = open_length(pts);
  auto [i, j] = first_self_intersection(pts);
  if (i >= 0) {
    Polyline2 head(pts.begin(), pts.begin() + i + 1), tail(pts.begin() + j + 1, pts.end());
    const double before = open_length(head), after = open_length(tail) + (pts[j + 1] - pts[j]).norm();
    if (before > 0.1 * length || after > 0.1 * length)
      throw InputError("the stroke crosses itself near " + format_point(intersection_point(pts[i], pts[i + 1], pts[j], pts[j + 1])) +
                       "; draw the silhouette as one loop");
    Polyline2 loop;
    loop.push_back(intersection_point(pts[i], pts[i + 1], pts[j], pts[j + 1]));
    loop.insert(loop.end(), pts.begin() + i + 1, pts.begin() + j + 1);
    pts = remove_duplicates(loop, 1e-9 * size, true);
  } else {
    // Closed when the gap between its ends is small against the stroke or against its point spacing (a
    // polygon given by its corners does not repeat its first point).
    const double gap = (pts.back() - pts.front()).norm();
    if (gap > std::max(0.15 * length, 2.5 * median_spacing(pts)))
      throw InputError("the stroke is not closed: its ends are " + std::to_string(gap) +
                       " cm apart; draw the silhouette as a closed loop");
    pts = remove_duplicates(pts, 1e-9 * size, true);
  }
  // Closing the loop may cross a hook at either end; cut such small loops too.
  pts = remove_small_loops(pts, 0.02 * perimeter(pts), true);
  if (pts.size() < 3) throw InputError("the stroke has fewer than three distinct points");
  if (const auto crossing = crossing_edges(pts); !crossing.empty()) {
    const size_t e = static_cast<size_t>(crossing.front());
    throw InputError("the stroke crosses itself near " + format_point(0.5 * (pts[e] + pts[(e + 1) % pts.size()])) +
                     "; draw the silhouette as one loop");
  }
  const double area = signed_area(pts);
  const double per = perimeter(pts);
  if (std::abs(area) < 1e-3 * per * per) throw InputError("the stroke encloses almost no area");
  if (area < 0) std::reverse(pts.begin(), pts.end());
  return pts;
}

CreateOperation::CreateOperation(Polyline2 stroke, View view, CreateParams params)
    : silhouette_(prepare_silhouette(stroke)), view_(view), params_(params) {
  size_ = bounding_box(silhouette_).diagonal().norm();
}

std::unique_ptr<Operation> CreateOperation::from_input(const OpInput& in) {
  params::check_fields(in.params, {"op", "stroke", "view"}, in.path);
  return std::make_unique<CreateOperation>(params::read_stroke(in.params, "stroke", in.path), in.view);
}

void CreateOperation::construct(Model& model) {
  if (!model.pattern.patches.empty())
    throw InputError("create needs an empty canvas: the design already has a model (create must be the first op)");
  const double area = signed_area(silhouette_);
  const double per = perimeter(silhouette_);

  // Resolution: the edge length that gives target_vertices by pillow_vertex_estimate.
  double h = model.edge_length;
  if (h <= 0) h = std::sqrt(4.0 * area / (std::sqrt(3.0) * params_.target_vertices));
  auto estimate = [&](double edge) { return pillow_vertex_estimate(area, edge); };
  if (estimate(h) > params::kMaxVertices)
    throw InputError("edge_length " + std::to_string(h) + " cm gives about " + std::to_string(int64_t(estimate(h))) +
                     " vertices, more than the limit of " + std::to_string(int64_t(params::kMaxVertices)));

  // The fabric cannot follow details smaller than an edge; the jitter of a hand (or of a tablet) only
  // makes the outline ragged. Low-pass the stroke at half the edge length (Gaussian, sigma = h / 2, as
  // repeated (1/4, 1/2, 1/4) passes over points h / 8 apart) and fit to that.
  auto smoothed_at = [&](double edge) {
    Polyline2 dense = resample_closed(silhouette_, edge / 8.0, 64);
    for (int pass = 0; pass < 32; ++pass) dense = smooth_closed(dense, 1.0);
    return is_simple_polygon(dense) ? dense : resample_closed(silhouette_, edge / 8.0, 64);
  };
  Polyline2 smoothed;
  auto mesh_at = [&](double edge) {
    smoothed = smoothed_at(edge);
    Polyline2 outline = resample_closed(smoothed, edge, 12);
    if (!is_simple_polygon(outline))
      throw InputError("the stroke has parts narrower than the edge length " + std::to_string(edge) +
                       " cm; draw it wider or set a smaller edge_length");
    // A part much narrower than an edge makes the mesher refine down to its width (vertex counts
    // explode) and cannot be sewn at this resolution anyway.
    const auto [width, where] = narrowest_part(outline, 2.0 * edge, 0.25 * edge);
    if (width < 0.25 * edge) {
      const Eigen::Vector2d at = outline[static_cast<size_t>(where)];
      throw InputError("the stroke has a part only " + std::to_string(width) + " cm wide near (" +
                       std::to_string(at.x()) + ", " + std::to_string(at.y()) + "), under a quarter of the edge length " +
                       std::to_string(edge) + " cm; draw it wider or set a smaller edge_length");
    }
    const size_t budget = mesher_budget(area, edge, outline.size());
    try {
      return mesh_polygon(outline, edge, budget);
    } catch (const std::length_error&) {
      throw InputError("meshing the stroke at edge length " + std::to_string(edge) + " cm needs more than " +
                       std::to_string(budget) + " vertices (it has very narrow parts); draw it wider or set a smaller edge_length");
    }
  };
  // A fine model fits its outline first on a coarse mesh, where a fit step costs milliseconds, and then
  // once or twice at its own edge length (refine()); a stroke the coarse mesh cannot follow (a part
  // narrower than its edge) is fitted at the fine edge length from the start.
  const double fine_h = h;
  PlanarMesh pm;
  if (model.edge_length > 0 && params_.coarse_vertices > 0 && estimate(h) > 2.0 * params_.coarse_vertices) {
    const double coarse_h = std::sqrt(4.0 * area / (std::sqrt(3.0) * params_.coarse_vertices));
    try {
      pm = mesh_at(coarse_h);
      h = coarse_h;
    } catch (const InputError&) {
      pm = mesh_at(h);
    }
  } else {
    pm = mesh_at(h);
  }
  if (h != fine_h) smoothed = smoothed_at(fine_h);  // the fit's target: the stroke as the fine cloth can follow it
  if (model.edge_length <= 0) {
    // The mesher's edges come out shorter than its bound: correct once from the count it produced.
    const double n3 = 2.0 * pm.vertices.size() - per / h;
    if (n3 > 0) {
      h *= std::sqrt(n3 / params_.target_vertices);
      pm = mesh_at(h);
    }
    model.edge_length = h;
  }

  // The pattern is cut larger than the silhouette: a sewn flat pattern inflates to a smaller outline (two
  // discs to 0.763 of their radius, the Mylar balloon), so the first stuffed shape lands near the stroke
  // and the fit corrects only how this outline's shrink differs from a disc's.
  if (params_.inflated_size > 0 && params_.inflated_size != 1.0) {
    const Eigen::Vector2d c = bounding_box(silhouette_).center();
    for (auto& v : pm.vertices) v = c + (v - c) / params_.inflated_size;
  }

  pattern_edge_ = params_.inflated_size > 0 ? h / params_.inflated_size : h;
  fine_pattern_edge_ = pattern_edge_ * model.edge_length / h;
  cloth_edge_ = model.edge_length;
  front_id_ = model.pattern.next_patch_id++;
  back_id_ = model.pattern.next_patch_id++;
  seam_ids_ = {model.pattern.next_seam_id, model.pattern.next_seam_id + 1};
  model.pattern.next_seam_id += 2;
  TwoSided sides = make_two_sided(pm, front_id_, back_id_);
  // The flat two-sided mesh in the plane through the world origin facing the viewer; the mesh's own
  // origin is the stroke's centre, so its float positions stay precise however far away it was drawn.
  {
    const Eigen::Vector2d c = bounding_box(silhouette_).center();
    model.origin = view_.to_world(c.x(), c.y(), 0.0);
  }
  std::vector<Eigen::Vector3d> flat(sides.num_vertices3d);
  for (size_t i = 0; i < pm.vertices.size(); ++i)
    flat[i] = flat[sides.back_v3[i]] = view_.to_world(pm.vertices[i].x(), pm.vertices[i].y(), 0.0);
  install(model, std::move(sides), pm, flat);
  target_ = std::make_unique<PolygonDistance>(std::move(smoothed));
  iteration_ = 0;
  align_rot_.setIdentity();
  align_shift_.setZero();
  best_mean_ = INFINITY;
  since_best_ = 0;
  last_uniform_demand_ = last_uniform_move_ = 0.0;
  last_rim_.clear();
  remeshes_ = 0;
}

void CreateOperation::install(Model& model, TwoSided sides, const PlanarMesh& pm, const std::vector<Eigen::Vector3d>& world) {
  rim_ = sides.rim;
  install_two_sided(model, std::move(sides), pm.vertices, world, seam_ids_);
  const Pattern& pattern = model.pattern;
  const Patch& front = pattern.patch(front_id_);
  relaxer_.reset();  // factored when a step first moves this mesh's outline (a refined mesh may need none)
  tri_area0_.clear();
  for (const auto& t : front.triangles())
    tri_area0_.push_back(triangle_area(pm.vertices[t[0]], pm.vertices[t[1]], pm.vertices[t[2]]));
  Polyline2 outline;
  for (int32_t v : rim_) outline.push_back(pm.vertices[v]);
  rim_spacing_ = arc_length_fractions(outline);  // the same topology serves the mirrored back patch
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

Polyline2 CreateOperation::fine_outline(const Pattern& pattern) const {
  // The coarse outline's corners would show as kinks on the fine mesh: low-pass it at the coarse spacing
  // (Gaussian, sigma about half of it) over points at the fine spacing.
  const std::vector<Eigen::Vector2d> uv = pattern.patch(front_id_).all_uv();
  Polyline2 outline;
  for (int32_t v : rim_) outline.push_back(uv[v]);
  const double ratio = pattern_edge_ / fine_pattern_edge_;
  Polyline2 dense = resample_closed(outline, fine_pattern_edge_, 12);
  const int passes = std::clamp(static_cast<int>(std::lround(0.5 * ratio * ratio)), 1, 400);
  for (int pass = 0; pass < passes; ++pass) dense = smooth_closed(dense, 1.0);
  if (!is_simple_polygon(dense)) dense = outline;
  return dense;
}

void CreateOperation::while_settling(const Pattern& pattern) {
  // The coarse level is over: mesh the fine level while the solver settles the coarse shape it starts from.
  if (settled_ && !fine_mesh_) fine_mesh_ = mesh_outline(fine_outline(pattern), fine_pattern_edge_);
}

FitStatus CreateOperation::refine(Model& model, FitStatus st) {
  const std::vector<Eigen::Vector2d> uv = model.pattern.patch(front_id_).all_uv();
  // Meshed here unless while_settling() did it (a runner that does not settle).
  std::optional<FreshMesh> fresh =
      fine_mesh_ ? std::move(*fine_mesh_) : mesh_outline(fine_outline(model.pattern), fine_pattern_edge_);
  fine_mesh_.reset();
  settled_ = false;
  const double coarse_edge = pattern_edge_;
  pattern_edge_ = fine_pattern_edge_;
  if (!fresh || !place(model, std::move(*fresh), uv, true)) {
    // The model stays at the coarse resolution, not the design's: never a converged result.
    pattern_edge_ = coarse_edge;
    FitStatus failed = finish(st, "the fitted outline could not be meshed at the design's edge length");
    failed.converged = false;
    failed.note = "the fitted outline could not be meshed at the design's edge length " +
                  std::to_string(model.edge_length) + " cm; the model is the coarse one";
    return failed;
  }
  // A new fit at the fine level: its own iteration count, stall test and gains.
  iteration_ = 0;
  best_mean_ = INFINITY;
  since_best_ = 0;
  last_uniform_demand_ = last_uniform_move_ = 0.0;
  last_rim_.clear();
  st.note = "refined to the design's edge length";
  return st;
}

std::optional<CreateOperation::FreshMesh> CreateOperation::mesh_outline(const std::vector<Eigen::Vector2d>& moved_outline,
                                                                       double edge) const {
  // Moves along converging normals overshoot at concave parts and tips: the moved outline may cross
  // itself or pinch. Take the region it winds around, without the parts too narrow to sew at this
  // resolution, and space its points as the mesher wants them.
  try {
    Polyline2 outline = repair_outline(moved_outline, 0.5 * edge);
    if (outline.size() < 3) return std::nullopt;
    outline = resample_closed(outline, edge, 12);
    if (!is_simple_polygon(outline) || narrowest_part(outline, 2.0 * edge, 0.25 * edge).first < 0.25 * edge)
      return std::nullopt;
    const size_t budget = mesher_budget(signed_area(outline), edge, outline.size());
    FreshMesh fresh;
    fresh.pm = mesh_polygon(outline, edge, budget);
    fresh.sides = make_two_sided(fresh.pm, front_id_, back_id_);
    return fresh;
  } catch (const std::exception&) {
    return std::nullopt;  // Clipper, the mesher (its budget, CGAL's own checks) or a region in two parts
  }
}

bool CreateOperation::remesh(Model& model, const std::vector<Eigen::Vector2d>& moved_outline,
                             const std::vector<Eigen::Vector2d>& moved_uv) {
  std::optional<FreshMesh> fresh = mesh_outline(moved_outline, pattern_edge_);
  return fresh && place(model, std::move(*fresh), moved_uv, false);
}

bool CreateOperation::place(Model& model, FreshMesh fresh, const std::vector<Eigen::Vector2d>& moved_uv,
                            bool from_coarser) {
  for (const auto& p : moved_uv)
    if (!p.allFinite()) return false;
  PlanarMesh& pm = fresh.pm;
  TwoSided& sides = fresh.sides;
  // Each new vertex starts where the old shape has its place in the old patch (as the step moved it):
  // the solver restarts next to its new equilibrium, as after a step that kept the triangles.
  const Patch& old_front = model.pattern.patch(front_id_);
  const Patch& old_back = model.pattern.patch(back_id_);
  const auto old_tris = old_front.triangles();
  const double area_before = old_front.area();
  const TriangleLocator locator(moved_uv, old_tris, 2.0 * pattern_edge_);
  std::vector<Eigen::Vector3d> world(sides.num_vertices3d);
  const int32_t n = static_cast<int32_t>(pm.vertices.size());
  par::parallel_for(0, n, 1024, [&](const par::Range& r) {
    for (int32_t i = r.begin(); i != r.end(); ++i) {
      const auto hit = locator.locate(pm.vertices[i]);
      const auto& t = old_tris[std::max(hit.triangle, 0)];  // -1 only for a non-finite point
      Eigen::Vector3d f = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
      for (int c = 0; c < 3; ++c) {
        f += hit.weights[c] * model.world(old_front.vertex3d(t[c]));
        b += hit.weights[c] * model.world(old_back.vertex3d(t[c]));  // the back is the front's mirror: same indices
      }
      if (sides.back_v3[i] == i) {
        world[i] = 0.5 * (f + b);  // a rim vertex: both sides meet there
      } else {
        world[i] = f;
        world[sides.back_v3[i]] = b;
      }
    }
  });
  // Each new face lies on the old face under its centroid: the solver carries that face's stress over.
  auto face_offsets = [&] {
    std::pair<int32_t, int32_t> at{0, 0};
    int32_t offset = 0;
    for (const Patch& p : model.pattern.patches) {
      if (p.id == front_id_) at.first = offset;
      if (p.id == back_id_) at.second = offset;
      offset += p.num_triangles();
    }
    return at;
  };
  const auto [old_front_at, old_back_at] = face_offsets();
  std::vector<int32_t> under(pm.triangles.size());
  par::parallel_for(0, static_cast<int32_t>(pm.triangles.size()), 1024, [&](const par::Range& r) {
    for (int32_t j = r.begin(); j != r.end(); ++j) {
      const auto& t = pm.triangles[j];
      under[j] = locator.locate((pm.vertices[t[0]] + pm.vertices[t[1]] + pm.vertices[t[2]]) / 3.0).triangle;
    }
  });
  install(model, std::move(sides), pm, world);
  const auto [front_at, back_at] = face_offsets();
  std::vector<int32_t>& origin = model.mesh.face_origin;
  origin.assign(model.mesh.num_faces(), -1);
  for (size_t j = 0; j < under.size(); ++j) {
    if (under[j] < 0) continue;
    origin[front_at + j] = old_front_at + under[j];
    origin[back_at + j] = old_back_at + under[j];  // the back's triangles are the front's, mirrored
  }
  const double growth = std::sqrt(std::abs(model.pattern.patch(front_id_).area() / area_before));
  if (std::isfinite(growth) && std::abs(growth - 1.0) > 1e-3) scale_about_centroid(model.mesh, growth);
  if (from_coarser) {
    // Refined from a coarser mesh: the shape read off it is flat on each coarse triangle, and pressure on a
    // flat facet is balanced by nothing. Diffuse the facets away over about their width (the 200k disc's
    // fine equilibrium: 120 iterations instead of 148; the bear's 184 instead of 208).
    const double ratio = std::sqrt(static_cast<double>(pm.triangles.size()) / old_tris.size());
    smooth_facets(model.mesh, std::clamp(static_cast<int>(std::lround(ratio * ratio)), 1, 200));
  }
  ++remeshes_;
  return true;
}

FitStatus CreateOperation::finish(FitStatus st, const std::string& why) const {
  st.done = true;
  st.converged = why.empty() || st.error_max <= params_.realizable_max * size_;
  st.note = why;
  if (!st.converged) {
    std::ostringstream msg;
    msg.precision(3);
    msg << std::fixed << "not realizable with two patches: the model stays up to " << st.error_max
        << " cm from the stroke near (" << worst_point_.x() << ", " << worst_point_.y() << ") (" << why << "); ";
    // A tip is rounded by the stuffing (to about the cloth's local half-width), a notch is bridged by it.
    const double r = target_ ? bend_radius(target_->polygon(), worst_point_, 2.0 * fine_pattern_edge_) : -1.0;
    // A part only a few edges wide is the mesh's limit, not the cloth's: its tube has too few triangles
    // around to inflate (a 1 cm tail converges at edge length 0.15, not at 0.3).
    const double width = r > 0 ? part_width(worst_point_, 4.0 * cloth_edge_) : INFINITY;
    if (width < 4.0 * cloth_edge_)
      msg << "the part there is only about " << width << " cm wide, " << std::setprecision(1) << width / cloth_edge_
          << " edges of the cloth mesh; set edge_length to about " << std::setprecision(3) << width / 7.0
          << " cm or less, or draw it wider";
    else if (r > 0)
      msg << "the stroke's tip there (radius about " << r << " cm) is sharper than stuffed cloth can be; draw it blunter";
    else msg << "sharp concavities need more seams";
    st.note = msg.str();
  }
  return st;
}

double CreateOperation::part_width(const Eigen::Vector2d& tip, double reach) const {
  // The largest circle inside the stroke whose centre is within reach of the tip: inside a part of width
  // w longer than reach its radius is w / 2; in a broad body it is about reach.
  constexpr int kSteps = 24;
  double half = 0.0;
  for (int i = -kSteps; i <= kSteps; ++i)
    for (int j = -kSteps; j <= kSteps; ++j) {
      const Eigen::Vector2d off(reach * i / kSteps, reach * j / kSteps);
      if (off.norm() > reach) continue;
      const Eigen::Vector2d p = tip + off;
      if (target_->inside(p)) half = std::max(half, target_->distance(p));
    }
  return 2.0 * half;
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

FitStatus CreateOperation::fit(Model& model) {
  FitStatus st = fit_step(model);
  // The mesh itself is moved only once, at the end, so the solver's warm start stays in its own frame.
  if (st.done) apply_alignment(model);
  return st;
}

FitStatus CreateOperation::fit_step(Model& model) {
  ++iteration_;
  Patch& front = model.pattern.patch(front_id_);
  Patch& back = model.pattern.patch(back_id_);
  // The simulation leaves the model free to move as a rigid body (and changing the pattern nudges it);
  // compare shapes after a rigid fit of the rim to the stroke in the view plane.
  Polyline2 rim2d(rim_.size());
  for (size_t k = 0; k < rim_.size(); ++k) {
    const int32_t v = rim_[k];
    rim2d[k] = view_.to_view(model.world(v)).head<2>();
  }
  align_rigidly(rim2d);

  // Gap between each simulated rim vertex (seen in the view) and the stroke: > 0 inside (grow).
  std::vector<double> gap(rim_.size());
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
  // The rim may lie on the stroke everywhere and still leave part of it unreached (the tip of a narrow
  // part or spike): the largest gap is taken both ways. A rim point's own gap, to the nearest stroke,
  // misses that: at the short end of a narrow tail the stroke's sides are half its width away, its tip
  // centimetres. So the rim vertex nearest to an unreached stroke point grows by that point's distance.
  {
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

  // The coarse level's end, whatever the reason, is where the fine level starts.
  const bool coarse = pattern_edge_ > fine_pattern_edge_ * (1.0 + 1e-9);
  if (coarse && settled_) return refine(model, st);
  // At the coarse level's end, the fine mesh is made while the coarse shape settles (the fine level then
  // starts nearer its equilibrium): this step leaves the model as it is.
  auto end = [&](const std::string& why) {
    if (!coarse) return finish(st, why);
    settled_ = true;
    st.settle = true;
    return st;
  };
  if (st.error_mean < params_.tolerance_mean * size_ && st.error_max < params_.tolerance_max * size_) return end("");
  if (st.error_mean < best_mean_ * 0.98) {
    best_mean_ = st.error_mean;
    since_best_ = 0;
  } else if (++since_best_ >= params_.stall_iterations) {
    return end("the fit stopped improving");
  }
  if (iteration_ >= params_.max_iterations) return end("the fit reached its iteration limit");

  // Move each outline vertex along its outward normal by its gap (smoothing the moved outline every few
  // iterations). Where a move would make the outline cross itself or fold a triangle, halve the moves of
  // the outline vertices involved and try again; vertices that keep failing stay where they are.
  const std::vector<Eigen::Vector2d> uv0 = front.all_uv();
  const size_t nr = rim_.size();
  std::vector<Eigen::Vector2d> outline0(nr), move(nr);
  for (size_t k = 0; k < nr; ++k) outline0[k] = uv0[rim_[k]];
  // The simulated rim wrinkles where the cloth is compressed; low-pass the gaps along the outline so the
  // pattern follows the stroke, not the wrinkles.
  // Over a length fixed against the model's size, whatever the resolution: n passes of (1/4, 1/2, 1/4)
  // spread a gap over sqrt(n / 2) outline edges. (A fixed count of passes left the gaps of a 200k-vertex
  // bear rough at the scale of its edges, and the fit stalled on folds near its ears.)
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
  damp_oscillations(rim2d, step);
  {
    std::vector<Eigen::Vector2d> moved(nr);
    for (size_t k = 0; k < nr; ++k) moved[k] = outline0[k] + step[k] * outward_normal(outline0, k);
    if (params_.smooth_every > 0 && iteration_ % params_.smooth_every == 0)
      moved = smooth_closed(moved, params_.smooth_weight);
    // Keep the outline's vertices spread along it as the mesher placed them: moves along converging
    // normals (in concave parts) would otherwise bunch them up into ever shorter edges.
    moved = redistribute_closed(moved, rim_spacing_);
    for (size_t k = 0; k < nr; ++k) move[k] = moved[k] - outline0[k];
  }
  // The uniform part of the move (growth about the outline's centroid, by least squares) scales the whole
  // patch; only the rest is spread over the interior by the relaxation. A pillow's first step is mostly
  // this growth (its silhouette is about 0.76 x its pattern), and the stuffed shape of a scaled pattern is
  // the scaled shape, so the solver then restarts next to its new equilibrium.
  std::vector<Eigen::Vector2d> base(uv0.size());
  bool scaled = false;
  {
    Eigen::Vector2d centre(0, 0);
    for (const auto& o : outline0) centre += o;
    centre /= static_cast<double>(nr);
    double num = 0.0, den = 0.0;
    for (size_t k = 0; k < nr; ++k) {
      num += move[k].dot(outline0[k] - centre);
      den += (outline0[k] - centre).squaredNorm();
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
    for (size_t k = 0; k < nr; ++k) move[k] += (grow - asked) * (outline0[k] - centre);
    last_uniform_demand_ = demand;
    last_uniform_move_ = (grow - 1.0) * rms;
    // The last, local steps are spread over the patch as they are.
    const double patch_growth = std::abs(grow - 1.0) < 0.01 ? 1.0 : grow;
    for (size_t v = 0; v < uv0.size(); ++v) base[v] = centre + patch_growth * (uv0[v] - centre);
    scaled = patch_growth != 1.0;
  }
  std::vector<int32_t> rim_slot(front.num_vertices(), -1);
  for (size_t k = 0; k < nr; ++k) rim_slot[rim_[k]] = static_cast<int32_t>(k);
  const auto tris = front.triangles();
  if (!relaxer_) relaxer_.emplace(front.num_vertices(), tris, front.boundary_flags());
  // Outline vertices blamed for a fold this close to it: about 2.3 of the mesh's edges (on the coarse level too).
  const double reach = 3.0 * model.edge_length * pattern_edge_ / fine_pattern_edge_;
  // The outline points by cells `reach` wide: the 3 x 3 cells around a place hold every point nearer
  // than reach (a fold blames those; a scan of the whole outline per folded triangle was quadratic).
  Eigen::AlignedBox2d rim_box;
  for (const auto& o : outline0) rim_box.extend(o);
  const double rim_cell = std::max({reach, rim_box.sizes().maxCoeff() / 1024.0, 1e-12});
  const int rim_nx = nr > 0 ? static_cast<int>(rim_box.sizes().x() / rim_cell) + 1 : 1;
  const int rim_ny = nr > 0 ? static_cast<int>(rim_box.sizes().y() / rim_cell) + 1 : 1;
  auto rim_cell_of = [&](const Eigen::Vector2d& q) {
    return std::pair{std::clamp(static_cast<int>(std::floor((q.x() - rim_box.min().x()) / rim_cell)), 0, rim_nx - 1),
                     std::clamp(static_cast<int>(std::floor((q.y() - rim_box.min().y()) / rim_cell)), 0, rim_ny - 1)};
  };
  std::vector<int32_t> rim_start(static_cast<size_t>(rim_nx) * rim_ny + 1, 0), rim_points(nr);
  for (size_t k = 0; k < nr; ++k) {
    const auto [x, y] = rim_cell_of(outline0[k]);
    ++rim_start[static_cast<size_t>(y) * rim_nx + x + 1];
  }
  for (size_t c = 1; c < rim_start.size(); ++c) rim_start[c] += rim_start[c - 1];
  {
    std::vector<int32_t> next(rim_start.begin(), rim_start.end() - 1);
    for (size_t k = 0; k < nr; ++k) {
      const auto [x, y] = rim_cell_of(outline0[k]);
      rim_points[next[static_cast<size_t>(y) * rim_nx + x]++] = static_cast<int32_t>(k);
    }
  }
  std::vector<double> scale(nr, 1.0);
  std::vector<Eigen::Vector2d> full_outline, full_uv;  // the whole move, for a remeshing step
  constexpr int kHalvingAttempts = 6, kFreezingAttempts = 10, kAttempts = 16;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    std::vector<Eigen::Vector2d> outline(nr);
    for (size_t k = 0; k < nr; ++k) outline[k] = outline0[k] + scale[k] * move[k];
    std::vector<uint8_t> blame(nr, 0);
    for (int e : crossing_edges(outline))
      for (int d = -2; d <= 3; ++d) blame[(e + d + nr) % nr] = 1;  // the crossing edge and two on each side
    std::vector<Eigen::Vector2d> uv = base;
    for (size_t k = 0; k < nr; ++k) uv[rim_[k]] = outline[k];
    relaxer_->relax(base, uv);
    bool ok = std::find(blame.begin(), blame.end(), 1) == blame.end();
    if (ok) {
      for (const auto& t : tris) {
        // A triangle may not fold, nor shrink below min_area_ratio of its meshed area; one just above it
        // may still lose 1% per step (else a tiny move next to it blocks every step), so over the 20
        // iterations a triangle keeps at least about 0.82 x min_area_ratio: rest lengths never degenerate.
        const double a = triangle_area(uv[t[0]], uv[t[1]], uv[t[2]]);
        const double floor = std::min(params_.min_area_ratio * tri_area0_[&t - tris.data()],
                                      0.99 * triangle_area(base[t[0]], base[t[1]], base[t[2]]));
        if (a > 0 && a >= floor) continue;
        ok = false;
        const Eigen::Vector2d c = (uv0[t[0]] + uv0[t[1]] + uv0[t[2]]) / 3.0;
        if (c.allFinite()) {
          const auto [cx, cy] = rim_cell_of(c);
          for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, rim_ny - 1); ++y)
            for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, rim_nx - 1); ++x) {
              const size_t cell = static_cast<size_t>(y) * rim_nx + x;
              for (int32_t j = rim_start[cell]; j < rim_start[cell + 1]; ++j)
                if ((outline0[rim_points[j]] - c).norm() < reach) blame[rim_points[j]] = 1;
            }
        }
        for (int32_t v : t)
          if (rim_slot[v] >= 0) blame[rim_slot[v]] = 1;
      }
    }
    if (attempt == 0 && full_outline.empty()) {
      full_outline = outline;
      full_uv = uv;
    }
    if (ok && params_.remesh_below > 0) {
      // Held back to less than remesh_below of the move: the old triangles cannot follow the outline, so
      // mesh the whole move's outline afresh instead.
      double applied = 0.0, asked = 0.0;
      for (size_t k = 0; k < nr; ++k) {
        applied += scale[k] * move[k].norm();
        asked += move[k].norm();
      }
      if (applied < params_.remesh_below * asked && remesh(model, full_outline, full_uv)) return st;
    }
    if (ok) {
      // The stuffed shape of a pattern scaled by s is the old shape scaled by s (with the same stress per
      // unit of rho): start the solver from the shape scaled by the pattern's growth, so the first large
      // steps do not re-inflate the cloth from its old size.
      const double area_before = front.area();
      front.set_all_uv(uv);
      const double growth = std::sqrt(std::abs(front.area() / area_before));
      if (std::isfinite(growth) && std::abs(growth - 1.0) > 1e-3) scale_about_centroid(model.mesh, growth);
      for (int32_t i = 0; i < back.num_vertices(); ++i) back.set_uv(i, mirrored(uv[i]));
      model.update_rest_lengths();
      size_t held = 0;
      for (double sc : scale) held += sc < 0.99;
      if (held > 0)
        st.note = std::to_string(held) + " outline points moved less than asked, to keep the patch simple";
      return st;
    }
    if (scaled) {
      // The move breaks the patch even with its uniform part: try again the plain way, relaxing it all.
      scaled = false;
      base = uv0;
      --attempt;  // once: the plain way gets all its attempts
      continue;
    }
    // First halve the moves near the trouble, then hold those points still; a fold far from the outline
    // (the relaxation spreads every move over the patch) finally halves all moves.
    for (size_t k = 0; k < nr; ++k) {
      if (attempt + 1 < kHalvingAttempts) {
        if (blame[k]) scale[k] *= 0.5;
      } else if (attempt + 1 < kFreezingAttempts) {
        if (blame[k]) scale[k] = 0.0;
      } else {
        scale[k] *= 0.5;
      }
    }
  }
  // Every move, however small, breaks the patch: mesh the moved outline afresh, or stay with the pattern.
  if (params_.remesh_below > 0 && remesh(model, full_outline, full_uv)) return st;
  return end("the outline cannot move further without crossing itself or folding the patch");
}

void register_create(OperationRegistry& registry) {
  using On = Refusal::On;
  registry.add("create", "a closed silhouette stroke on an empty canvas: two patches sewn at the rim, inflated and fitted",
               &CreateOperation::from_input,
               {
                   {On::EmptyCanvas, R"({})", "stroke: missing"},
                   {On::EmptyCanvas, R"({"stroke": 5})", "not a list of [x, y] points"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [1, "a"], [1, 1]]})", "is not a number"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [0, 0], [0, 0]]})", "too small"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [0, 0], [1, 1]]})", "fewer than three distinct points"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [1, 1], [2, 2], [3, 3]]})", "encloses almost no area"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [10, 10], [10, 0], [0, 10]]})", "crosses itself"},
                   {On::EmptyCanvas, R"({"stroke": [[5, 0], [3.5, 3.5], [0, 5], [-3.5, 3.5], [-5, 0]]})", "not closed"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [1, 0], [1, 1]], "bogus": true})", "bogus: unknown field"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [1, 0], [1, 1]], "view": "up"})", "view: not an object"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [1e9, 0], [1, 1]]})", "outside the limit"},
                   {On::EmptyCanvas, R"({"stroke": [[0, 0], [5000, 0], [5000, 0.001], [0, 0.001]]})", "almost no area"},
                   {On::Model, R"({"stroke": [[3, 0], [0, 3], [-3, 0], [0, -3]]})", "empty canvas"},
               });
}

}  // namespace plushie::ops
