// The cut operation (docs/ops/cut.md): the body cut along the swept stroke by the surgery layer, each
// loop closed by its unrolled cross-section, meshed and sewn to the cut edges, the stuffed shape carried
// over; then fitted, the body's cut edges moved until the stuffed rim lies on the stroke, the caps
// re-sized to them. Refusals leave the model as it was (the runner works on a copy).
#include "ops/cut/cut.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/core/union_find.hpp"
#include "engine/fit/outline_fitter.hpp"
#include "engine/geom/mesher.hpp"
#include "engine/op/params.hpp"
#include "engine/query/surface_query.hpp"
#include "engine/query/sweep_cut.hpp"
#include "engine/surgery/cross_section.hpp"
#include "engine/surgery/cut_pattern.hpp"
#include "engine/surgery/relocate.hpp"
#include "engine/surgery/sew_patch.hpp"

namespace plushie::ops {

namespace {

std::string place(const Eigen::Vector2d& p) {
  std::ostringstream s;
  s.precision(2);
  s << std::fixed << "(" << p.x() << ", " << p.y() << ")";
  return s.str();
}

}  // namespace

std::vector<Attachment> CutOperation::keep_or_remove_thin_parts(const Model& model, std::vector<double>& sides) const {
  // A thin part is held on the body along its base (docs/ops/part.md): a cut that takes the whole base
  // takes the part with it, one that keeps the whole base keeps the part whole (it is not cut: it hangs
  // on the body, not in it), and one through the base is refused.
  std::map<std::string, std::vector<const Attachment*>> by_part;
  for (const Attachment& a : model.attachments) by_part[a.part].push_back(&a);
  std::vector<Attachment> kept;
  for (const auto& [part, held] : by_part) {
    int on_kept = 0, on_removed = 0;
    Eigen::Vector3d crossed_at = Eigen::Vector3d::Zero();
    for (const Attachment* a : held) {
      int plus = 0;
      for (int32_t v : a->on) plus += sides[v] > 0;
      if (plus == 3) ++on_kept;
      else if (plus == 0) ++on_removed;
      else crossed_at = model.world(a->vertex);
    }
    if (on_kept + on_removed < static_cast<int>(held.size()) || (on_kept > 0 && on_removed > 0))
      throw InputError("the cut stroke crosses the base of the thin part \"" + params::printable_name(part) + "\"" +
                       (on_kept + on_removed < static_cast<int>(held.size()) ? " near " + place(view_.to_view(crossed_at).head<2>()) : "") +
                       "; cut beside it, or across all of its base to take it off");
    const double sign = on_kept > 0 ? 1.0 : -1.0;
    for (const Patch& p : model.pattern.patches)
      if (p.part == part)
        for (int32_t i = 0; i < p.num_vertices(); ++i) sides[p.vertex3d(i)] = sign * std::abs(sides[p.vertex3d(i)]);
    if (on_kept > 0)
      for (const Attachment* a : held) kept.push_back(*a);
  }
  return kept;
}

CutOperation::CutOperation(Polyline2 stroke, View view) : view_(view) {
  for (const auto& p : stroke)
    if (!p.allFinite()) throw InputError("the cut stroke has a point that is not a finite number");
  stroke_ = remove_duplicates(stroke, 1e-9, false);
  if (stroke_.size() < 2) throw InputError("the cut stroke has fewer than two distinct points");
  if (open_length(stroke_) < 1e-3) throw InputError("the cut stroke is too short (under 0.01 mm) to cut anything");
  const auto [i, j] = first_self_intersection(stroke_);
  if (i >= 0)
    throw InputError("the cut stroke crosses itself near " +
                     place(intersection_point(stroke_[i], stroke_[i + 1], stroke_[j], stroke_[j + 1])) +
                     "; draw it as one line across the model");
}

std::unique_ptr<Operation> CutOperation::from_input(const OpInput& in) {
  params::check_fields(in.params, {"op", "stroke", "view"}, in.path);
  return std::make_unique<CutOperation>(params::read_stroke(in.params, "stroke", in.path), in.view);
}

void CutOperation::construct(Model& model) {
  if (model.pattern.patches.empty()) throw InputError("cut needs a model: the canvas is empty (create one first)");
  const SurfaceQuery seen(model, view_);
  if (seen.over(stroke_.front()))
    throw InputError("the cut stroke starts on the model at " + place(stroke_.front()) + "; start it outside the model");
  if (seen.over(stroke_.back()))
    throw InputError("the cut stroke ends on the model at " + place(stroke_.back()) + "; end it outside the model");
  const double edge = model.edge_length > 0 ? model.edge_length : model.mesh.mean_rest_length();
  // Vertices nearer the swept surface than a quarter of an edge are pushed off it, so the split triangles
  // are no thinner than that: slivers' short edges are where the stretch limit holds worst (at 5% of an
  // edge, 7% stretch on a 0.06 cm edge of a cut at 8k vertices). The cut then wanders by up to a quarter
  // edge about the stroke.
  std::vector<double> sides = sweep_sides(model, view_, stroke_, 0.25 * edge);
  const std::vector<Attachment> attached = keep_or_remove_thin_parts(model, sides);
  const std::vector<SweepLoop> loops = sweep_loops(model, view_, stroke_, sides);
  if (loops.empty()) throw InputError("the cut stroke does not cross the model: it removes nothing or everything");
  for (const SweepLoop& loop : loops)
    if (!loop.closed || loop.crossings.size() < 3) throw std::logic_error("cut: a loop of the cut is not closed");
  PatternCut cut = cut_pattern(model.pattern, sides);
  const int32_t n3_body = cut.pattern.num_vertices3d();

  std::vector<int32_t> new_vertex(static_cast<size_t>(model.mesh.num_vertices()), -1);  // old 3D vertex -> new, -1 removed
  for (int32_t v = 0; v < n3_body; ++v)
    if (cut.vertex3d_from[v] >= 0) new_vertex[cut.vertex3d_from[v]] = v;
  // Old 3D edge -> the new 3D vertex where the cut crosses it.
  std::map<std::pair<int32_t, int32_t>, int32_t> crossing_id;
  for (int32_t v = 0; v < n3_body; ++v)
    if (cut.vertex3d_from[v] < 0) crossing_id[{cut.crossing_lo[v], cut.crossing_hi[v]}] = v;
  auto new_id = [&](const SweepCrossing& c) {
    const auto key = std::minmax(model.mesh.edge_v0[c.edge], model.mesh.edge_v1[c.edge]);
    const auto it = crossing_id.find({key.first, key.second});
    if (it == crossing_id.end()) throw std::logic_error("cut: a loop's crossing is not in the cut pattern");
    return it->second;
  };

  // What stays must be one piece (each cap joins its loop).
  {
    UnionFind uf(static_cast<size_t>(n3_body));
    for (const Patch& p : cut.pattern.patches)
      for (const auto& t : p.triangles()) {
        uf.join(p.vertex3d(t[0]), p.vertex3d(t[1]));
        uf.join(p.vertex3d(t[1]), p.vertex3d(t[2]));
      }
    for (const SweepLoop& loop : loops)
      for (const SweepCrossing& c : loop.crossings) uf.join(new_id(loop.crossings.front()), new_id(c));
    for (const Attachment& a : attached)  // a thin part is held to the body
      for (int32_t v : a.on) uf.join(new_vertex[a.vertex], new_vertex[v]);
    std::vector<uint8_t> root(static_cast<size_t>(n3_body), 0);
    int pieces = 0;
    for (int32_t v = 0; v < n3_body; ++v)
      if (!root[uf.find(v)]) {
        root[uf.find(v)] = 1;
        ++pieces;
      }
    if (pieces > 1)
      throw InputError("what stays of the model after this cut would fall into " + std::to_string(pieces) +
                       " separate pieces; cut so that one piece stays");
  }

  // The caps: each loop's cross-section unrolled, sized to the cut edges' pattern lengths, meshed; the
  // points the mesher adds on its outline are split into the body's cut edges at the same fractions
  // (split_boundary_edges), then each cap is sewn on (sew_patch).
  std::vector<Eigen::Vector3d> world = carried_positions(cut, model);
  const BoundaryEdges cut_edges(cut.pattern);
  auto cut_edge = [&](int32_t a, int32_t b) {  // the body's open edge from 3D vertex a to b
    const BoundaryEdges::Edge* e = cut_edges.find(a, b);
    if (!e || e->sewn) throw std::logic_error("cut: a cap edge has no cut edge to be sewn to");
    return e;
  };
  auto pattern_length = [&](const BoundaryEdges::Edge* e) {
    const Patch& p = cut.pattern.patches[e->patch];
    return (p.uv(e->to) - p.uv(e->from)).norm();
  };
  // The pattern's edges are longer than the cloth's by the stuffing's shrink: mesh the caps at the body's
  // own pattern spacing along the cut.
  double pattern_edge = edge;
  {
    double len2 = 0.0, len3 = 0.0;
    for (const SweepLoop& loop : loops)
      for (size_t k = 0; k < loop.crossings.size(); ++k) {
        const int32_t a = new_id(loop.crossings[k]), b = new_id(loop.crossings[(k + 1) % loop.crossings.size()]);
        const BoundaryEdges::Edge* e = cut_edges.find(a, b);
        if (!e) e = cut_edges.find(b, a);
        if (!e) continue;
        len2 += pattern_length(e);
        len3 += (world[b] - world[a]).norm();
      }
    if (len3 > 0) pattern_edge *= std::clamp(len2 / len3, 0.5, 2.0);
  }
  struct Cap {
    UnrolledLoop unrolled;
    Polyline2 sized;
    PlanarMesh pm;
    std::vector<int32_t> v3;  // per cap vertex: its 3D vertex (the outline's), -1 inside
  };
  std::vector<Cap> caps(loops.size());
  std::vector<EdgeSplit> splits;
  std::vector<std::pair<size_t, int32_t>> split_vertex;  // per split point, in order: (cap, cap vertex)
  rim_.clear();
  for (size_t l = 0; l < loops.size(); ++l) {
    Cap& cap = caps[l];
    cap.unrolled = unroll_loop(loops[l]);
    const Polyline2& outline = cap.unrolled.outline;
    const size_t n = outline.size();
    std::vector<int32_t> ids(n);
    for (size_t k = 0; k < n; ++k) ids[k] = new_id(loops[l].crossings[cap.unrolled.crossing[k]]);
    // The body edge each cap edge is sewn to runs the other way (both patches counter-clockwise).
    std::vector<double> lengths(n);
    // A cross-section with no area (the model has no depth along the stroke there: a flat model, a
    // sliver) or one whose outline runs against the cut edges (it folds) cannot close the cut.
    const Eigen::Vector2d near = view_.to_view(world[ids[0]]).head<2>();
    if (std::abs(signed_area(outline)) < 1e-6 * perimeter(outline) * perimeter(outline))
      throw InputError("the cut's cross-section near " + place(near) + " has no depth to close; cut where the model is stuffed");
    for (size_t k = 0; k < n; ++k) {
      const BoundaryEdges::Edge* e = cut_edges.find(ids[(k + 1) % n], ids[k]);
      if ((!e || e->sewn) && cut_edges.find(ids[k], ids[(k + 1) % n]))
        throw InputError("the cut's cross-section near " + place(near) + " folds over itself; cut with a smoother stroke");
      lengths[k] = pattern_length(cut_edge(ids[(k + 1) % n], ids[k]));
    }
    cap.sized = with_edge_lengths(outline, lengths);
    const Polyline2& sized = cap.sized;
    if (!is_simple_polygon(sized))
      throw InputError("the cut's cross-section near " + place(view_.to_view(world[ids[0]]).head<2>()) +
                       " folds over itself; cut with a smoother stroke");
    try {
      const size_t budget = static_cast<size_t>(std::min<double>(
          params::kMaxVertices, 8.0 * std::abs(signed_area(sized)) / (std::sqrt(3.0) * pattern_edge * pattern_edge) + 4.0 * n + 1000));
      cap.pm = mesh_polygon(sized, pattern_edge, budget);
    } catch (const std::exception& e) {
      throw InputError("the cut's cross-section near " + place(view_.to_view(world[ids[0]]).head<2>()) +
                       " could not be meshed (" + e.what() + "); cut with a smoother stroke");
    }
    const PlanarMesh& pm = cap.pm;
    // The outline's points, kept by the mesher, are the crossings.
    std::map<std::pair<double, double>, int32_t> index_of;
    for (size_t i = 0; i < pm.vertices.size(); ++i) index_of[{pm.vertices[i].x(), pm.vertices[i].y()}] = static_cast<int32_t>(i);
    std::vector<int32_t> corner(n);
    cap.v3.assign(pm.vertices.size(), -1);
    for (size_t k = 0; k < n; ++k) {
      const auto it = index_of.find({sized[k].x(), sized[k].y()});
      if (it == index_of.end()) throw std::logic_error("cut: the mesher moved a cap outline point");
      corner[k] = it->second;
      cap.v3[corner[k]] = ids[k];
    }
    // The cap's outline by its boundary edges (used by one triangle).
    std::map<std::pair<int32_t, int32_t>, int> uses;
    for (const auto& t : pm.triangles)
      for (int c = 0; c < 3; ++c) ++uses[std::minmax(t[c], t[(c + 1) % 3])];
    std::map<int32_t, int32_t> next_on_boundary;
    for (const auto& t : pm.triangles)
      for (int c = 0; c < 3; ++c)
        if (uses[std::minmax(t[c], t[(c + 1) % 3])] == 1) next_on_boundary[t[c]] = t[(c + 1) % 3];
    // The points between corner k and k + 1 split the body's edge from ids[k + 1] to ids[k], nearest
    // ids[k + 1] first.
    for (size_t k = 0; k < n; ++k) {
      const int32_t from = corner[k], to = corner[(k + 1) % n];
      std::vector<int32_t> between;
      for (int32_t v = next_on_boundary.at(from); v != to; v = next_on_boundary.at(v)) {
        between.push_back(v);
        if (between.size() > pm.vertices.size()) throw std::logic_error("cut: the cap's boundary does not close");
      }
      if (between.empty()) continue;
      const double len = (sized[(k + 1) % n] - sized[k]).norm();
      EdgeSplit split{ids[(k + 1) % n], ids[k], {}};
      for (auto it = between.rbegin(); it != between.rend(); ++it) {
        const double f = len > 0 ? (pm.vertices[*it] - sized[k]).norm() / len : 0.5;
        split.at.push_back(std::clamp(1.0 - f, 1e-9, 1.0 - 1e-9));
        split_vertex.push_back({l, *it});
      }
      splits.push_back(std::move(split));
    }
    for (int32_t id : ids) rim_.push_back(id);
  }
  SplitEdges split = split_boundary_edges(std::move(cut.pattern), splits);
  for (size_t j = 0; j < split_vertex.size(); ++j) {
    caps[split_vertex[j].first].v3[split_vertex[j].second] = n3_body + static_cast<int32_t>(j);
    const double t = split.edge_t[j];
    world.push_back((1.0 - t) * world[split.edge_a[j]] + t * world[split.edge_b[j]]);
  }
  Pattern pattern = std::move(split.pattern);
  const int32_t first_cap_id = pattern.next_patch_id;
  const std::vector<double> at = cumulative_lengths(stroke_);
  for (size_t l = 0; l < caps.size(); ++l) {
    Cap& cap = caps[l];
    const size_t n = cap.sized.size();
    Patch patch = Patch::from_triangles(pattern.next_patch_id, "cut-" + std::to_string(l + 1), cap.pm.vertices,
                                        cap.pm.triangles, cap.v3);
    patch.part = pattern.patches.empty() ? "body" : pattern.patches.front().part;
    if (static_cast<size_t>(pattern.num_vertices3d()) != world.size())
      throw std::logic_error("cut: the sewn cap's 3D vertices do not follow the body's");
    SewnPatch sewn = sew_patch(std::move(pattern), std::move(patch));
    // Its inner points: new 3D vertices on the swept surface, where the unrolled section puts them.
    Eigen::Vector2d c_sized(0, 0), c_unrolled(0, 0);
    for (size_t k = 0; k < n; ++k) {
      c_sized += cap.sized[k];
      c_unrolled += cap.unrolled.outline[k];
    }
    c_sized /= static_cast<double>(n);
    c_unrolled /= static_cast<double>(n);
    const double shrink = perimeter(cap.unrolled.outline) / perimeter(cap.sized);
    for (int32_t i : sewn.new_vertices) {
      const Eigen::Vector2d sd = c_unrolled + shrink * (cap.pm.vertices[i] - c_sized);
      const double s = std::clamp(sd.x(), 0.0, at.back());
      size_t seg = 0;
      while (seg + 2 < at.size() && at[seg + 1] < s) ++seg;
      const double span = at[seg + 1] - at[seg];
      const double f = span > 0 ? (s - at[seg]) / span : 0.0;
      const Eigen::Vector2d xy = (1.0 - f) * stroke_[seg] + f * stroke_[seg + 1];
      world.push_back(view_.to_world(xy.x(), xy.y(), sd.y()));
    }
    pattern = std::move(sewn.pattern);
  }

  // The old faces under the kept ones (through both maps), none under the caps': the solver's stress
  // carries over.
  std::vector<int32_t> origin = face_origin(model.pattern, cut.patches, split.patches, pattern);
  model.pattern = std::move(pattern);
  model.attachments.clear();
  for (Attachment a : attached) {
    a.vertex = new_vertex[a.vertex];
    for (int32_t& v : a.on) v = new_vertex[v];
    model.attachments.push_back(std::move(a));
  }
  const Eigen::Vector3d o = model.origin;
  std::vector<float> stress = std::move(model.mesh.face_stress);  // the old faces', read through face_origin
  model.mesh = SimMesh{};
  model.mesh.x.resize(world.size());
  model.mesh.y.resize(world.size());
  model.mesh.z.resize(world.size());
  model.mesh.pinned.assign(world.size(), 0);
  model.origin = o;
  for (size_t v = 0; v < world.size(); ++v) model.set_world(static_cast<int32_t>(v), world[v]);
  model.compile();
  model.mesh.face_origin = std::move(origin);
  model.mesh.face_stress = std::move(stress);
  const std::string problem = model.validity_problem();
  if (!problem.empty()) throw std::logic_error("cut: the cut model breaks an invariant: " + problem);
  prepare_fit(model, first_cap_id);
}

void CutOperation::prepare_fit(Model& model, int32_t first_cap_id) {
  // The cut's vertices: the caps' outlines (every crossing, and the points split into the body).
  Eigen::AlignedBox3d box;
  for (int32_t v = 0; v < model.mesh.num_vertices(); ++v) box.extend(model.world(v));
  size_ = box.diagonal().norm();
  std::vector<uint8_t> on_cut(static_cast<size_t>(model.mesh.num_vertices()), 0);
  cap_ids_.clear();
  for (const Patch& p : model.pattern.patches)
    if (p.id >= first_cap_id) {
      cap_ids_.push_back(p.id);
      const auto loops = p.boundary_loops();  // held: a range-for over .front() of a temporary dangles
      for (int32_t v : loops.front()) on_cut[p.vertex3d(v)] = 1;
    }
  // Each body patch's stretches of cut edges (both ends on the cut), in its boundary's order: the
  // fitter's runs. A stretch all round a loop (a hole) is a closed run.
  fit::FitParams params;
  params.two_way = false;     // the stroke runs on past the model
  params.remesh_below = 0.0;  // no remeshing: a step that cannot be applied ends the fit
  // The rim cannot reach the stroke where its runs end at old seams (those ends stay put) and the caps
  // bulge: steps that gain under 0.1% of the size are the last few tenths of a millimetre, not worth a
  // second of a 40k-vertex model's time.
  params.stall_gain = 0.001;
  params.stall_iterations = 3;
  fitters_.clear();
  cut_edge_.clear();
  for (const Patch& p : model.pattern.patches) {
    if (p.id >= first_cap_id) continue;
    for (const auto& loop : p.boundary_loops()) {
      const size_t n = loop.size();
      auto cut_edge = [&](size_t k) { return on_cut[p.vertex3d(loop[k % n])] && on_cut[p.vertex3d(loop[(k + 1) % n])]; };
      std::vector<uint8_t> is_cut(n);
      for (size_t k = 0; k < n; ++k) {
        is_cut[k] = cut_edge(k);
        if (is_cut[k]) cut_edge_[{p.vertex3d(loop[k]), p.vertex3d(loop[(k + 1) % n])}] = {p.id, loop[k], loop[(k + 1) % n]};
      }
      auto add_run = [&](std::vector<int32_t> vertices, bool closed) {
        fit::FitRun run;
        run.patch = p.id;
        run.vertices = std::move(vertices);
        run.closed = closed;
        run.still_partners = cap_ids_;
        fitters_.emplace_back(stroke_, false, view_, params, size_);
        fitters_.back().set_run(model, std::move(run));
      };
      if (std::all_of(is_cut.begin(), is_cut.end(), [](uint8_t c) { return c != 0; })) {
        add_run(loop, true);
        continue;
      }
      for (size_t k = 0; k < n; ++k) {
        if (!is_cut[k] || is_cut[(k + n - 1) % n]) continue;  // a stretch starts at edge k
        std::vector<int32_t> run{loop[k]};
        for (size_t j = k; is_cut[j % n]; ++j) run.push_back(loop[(j + 1) % n]);
        if (run.size() >= 3) add_run(std::move(run), false);
      }
    }
  }
  fitted_.assign(fitters_.size(), 0);
  cap_relaxers_.clear();
}

std::pair<double, double> CutOperation::rim_gaps(const Model& model) const {
  const PolygonDistance curve(stroke_, false);
  double mean = 0.0, largest = 0.0;
  for (int32_t v : rim_) {
    const double d = curve.distance(view_.to_view(model.world(v)).head<2>());
    mean += d;
    largest = std::max(largest, d);
  }
  return {rim_.empty() ? 0.0 : mean / static_cast<double>(rim_.size()), largest};
}

void CutOperation::resize_caps(Model& model) {
  for (int32_t id : cap_ids_) {
    Patch& cap = model.pattern.patch(id);
    const std::vector<int32_t> loop = cap.boundary_loops().front();
    const size_t n = loop.size();
    Polyline2 outline(n);
    std::vector<double> lengths(n);
    for (size_t k = 0; k < n; ++k) {
      outline[k] = cap.uv(loop[k]);
      const int32_t a = cap.vertex3d(loop[k]), b = cap.vertex3d(loop[(k + 1) % n]);
      auto it = cut_edge_.find({b, a});
      if (it == cut_edge_.end()) it = cut_edge_.find({a, b});
      if (it == cut_edge_.end()) throw std::logic_error("cut: a cap edge has no cut edge");
      const Patch& body = model.pattern.patch(it->second[0]);
      lengths[k] = (body.uv(it->second[2]) - body.uv(it->second[1])).norm();
    }
    const Polyline2 sized = with_edge_lengths(outline, lengths);
    const std::vector<Eigen::Vector2d> before = cap.all_uv();
    std::vector<Eigen::Vector2d> after = before;
    for (size_t k = 0; k < n; ++k) after[loop[k]] = sized[k];
    auto it = cap_relaxers_.find(id);
    if (it == cap_relaxers_.end())
      it = cap_relaxers_.emplace(id, LaplacianRelaxer(cap.num_vertices(), cap.triangles(), cap.boundary_flags())).first;
    it->second.relax(before, after);
    cap.set_all_uv(after);
  }
  model.update_rest_lengths();
}

FitStatus CutOperation::fit(Model& model) {
  // Each stretch's fitter steps until its own fit ends, the caps re-sized after; the op is done when all
  // have ended. The report gives the rim's plain distances to the stroke (not the fitter's low-passed
  // ones); converged when every fitter is, or when the rim lies within 2% of the size of the stroke on
  // average and 5% everywhere.
  FitStatus st;
  bool all_done = true, all_converged = true, moved = false;
  std::string note;
  for (size_t i = 0; i < fitters_.size(); ++i) {
    if (fitted_[i]) continue;
    const FitStatus step = fitters_[i].step(model);
    if (step.done) {
      fitted_[i] = 1;
      all_converged = all_converged && step.converged;
      if (!step.converged && note.empty()) note = step.note;
    } else {
      all_done = false;
      moved = true;
    }
  }
  if (moved) resize_caps(model);
  const auto [mean, largest] = rim_gaps(model);
  st.error_mean = mean;
  st.error_max = largest;
  st.done = all_done;
  if (st.done) {
    st.converged = all_converged || (mean < 0.02 * size_ && largest < 0.05 * size_);
    if (!st.converged) st.note = "the cut's rim stays up to " + std::to_string(largest) + " cm from the stroke (" + note + ")";
  }
  return st;
}

void register_cut(OperationRegistry& registry) {
  using On = Refusal::On;
  registry.add("cut", "a stroke across the model: what lies right of it is removed, a flat patch closes the cut",
               &CutOperation::from_input,
               {
                   {On::Model, R"({})", "stroke: missing"},
                   {On::Model, R"({"stroke": [[-10, 0]]})", "fewer than two"},
                   {On::Model, R"({"stroke": [[-10, 0], [10, 0], [10, 5], [0, -5]]})", "crosses itself"},
                   {On::Model, R"({"stroke": [[0, 0], [10, 0]]})", "starts on the model"},
                   {On::Model, R"({"stroke": [[-10, 0], [0, 0]]})", "ends on the model"},
                   {On::Model, R"({"stroke": [[-10, 20], [10, 20]]})", "does not cross the model"},
                   {On::Model, R"({"stroke": [[-10, 0], [10, 0]], "bogus": 1})", "bogus: unknown field"},
                   {On::EmptyCanvas, R"({"stroke": [[-10, 0], [10, 0]]})", "canvas is empty"},
               });
}

}  // namespace plushie::ops
