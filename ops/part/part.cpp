// The part operation (docs/ops/part.md): the stroke's ends placed on the body, the stroke projected onto
// the plane through them that faces the viewer, the part meshed in that plane and added to the model;
// then fitted so that its silhouette in the op's view lies on the stroke. Refusals leave the model as it
// was (the runner works on a copy).
#include "ops/part/part.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/geom/mesher.hpp"
#include "engine/op/params.hpp"
#include "engine/query/surface_query.hpp"
#include "engine/surgery/cut_pattern.hpp"
#include "engine/surgery/relocate.hpp"
#include "engine/surgery/sew_patch.hpp"
#include "engine/surgery/two_sided.hpp"

namespace plushie::ops {

namespace {

constexpr double kInflatedSize = 0.763;  // a stuffed pocket's silhouette over its pattern's (create's too)

std::string place(const Eigen::Vector2d& p) {
  std::ostringstream s;
  s.precision(2);
  s << std::fixed << "(" << p.x() << ", " << p.y() << ")";
  return s.str();
}

std::string cm(double x) {
  std::ostringstream s;
  s.precision(2);
  s << std::fixed << x << " cm";
  return s.str();
}

// The open polyline at about `spacing`, its two ends kept.
Polyline2 resample_open(const Polyline2& open, double spacing) {
  const std::vector<double> at = cumulative_lengths(open);
  const double total = at.back();
  const int n = std::max(1, static_cast<int>(std::ceil(total / spacing - 1e-9)));
  Polyline2 out{open.front()};
  size_t seg = 0;
  for (int k = 1; k < n; ++k) {
    const double s = total * k / n;
    while (seg + 2 < at.size() && at[seg + 1] < s) ++seg;
    const double span = at[seg + 1] - at[seg];
    const double f = span > 0 ? (s - at[seg]) / span : 0.0;
    out.push_back((1.0 - f) * open[seg] + f * open[seg + 1]);
  }
  out.push_back(open.back());
  return out;
}


// The side of a pocket's pattern along its stroke (from the base's one end to the other, x along the base):
// the hand's jitter low-passed (sigma the larger of 0.5% of its size and a tenth of its width), then grown
// outward by the stuffing's shrink, 0.3 x its width (twice its area over its perimeter, closed by the base),
// tapered to nothing over a width at the base's ends, which stay. `width` is set to that width.
Polyline2 pocket_side(Polyline2 drawn, double& width) {
  auto lowpassed = [](const Polyline2& pts, double sigma) {
    std::vector<double> xs, ys;
    for (const auto& p : pts) {
      xs.push_back(p.x());
      ys.push_back(p.y());
    }
    xs = lowpass_along(pts, xs, sigma, false);
    ys = lowpass_along(pts, ys, sigma, false);
    Polyline2 out;
    for (size_t k = 0; k < pts.size(); ++k) out.emplace_back(xs[k], ys[k]);
    out.front() = pts.front();
    out.back() = pts.back();
    return out;
  };
  const double width0 = 2.0 * std::abs(signed_area(drawn)) / perimeter(drawn);
  drawn = lowpassed(drawn, std::max(0.005 * bounding_box(drawn).diagonal().norm(), 0.1 * width0));
  width = 2.0 * std::abs(signed_area(drawn)) / perimeter(drawn);
  const double out_sign = signed_area(drawn) > 0 ? 1.0 : -1.0;  // the stroke then runs with the inside on its left
  const std::vector<double> along = cumulative_lengths(drawn);
  const Polyline2 heading = lowpassed(drawn, 0.25 * width);  // the directions the growth takes
  auto grown = [&](double by) {
    Polyline2 g = drawn;
    for (size_t k = 1; k + 1 < drawn.size(); ++k) {
      const Eigen::Vector2d t = (heading[k + 1] - heading[k - 1]).normalized();
      const Eigen::Vector2d outward = out_sign * Eigen::Vector2d(t.y(), -t.x());
      const double from_end = std::min(along[k], along.back() - along[k]);
      const double ramp = std::sin(0.5 * 3.14159265358979 * std::min(1.0, from_end / std::max(width, 1e-9)));
      g[k] = drawn[k] + by * ramp * outward;
    }
    return g;
  };
  Polyline2 stroke_side = grown(0.3 * width);
  for (double by = 0.15 * width; !is_simple_polygon(stroke_side) && by > 0.01 * width; by *= 0.5) stroke_side = grown(by);
  if (!is_simple_polygon(stroke_side)) stroke_side = drawn;
  return stroke_side;
}

// A part's outline (the stroke side, then the base) meshed: turned counter-clockwise (`reversed` says
// whether it was), refused when it crosses itself, encloses almost nothing, or is too large to mesh.
PlanarMesh mesh_part(Polyline2& outline, double pattern_edge, bool& reversed) {
  reversed = signed_area(outline) < 0;
  if (reversed) std::reverse(outline.begin(), outline.end());
  if (!is_simple_polygon(outline))
    throw InputError("the part stroke folds back over its own base line; draw it out from the body and back");
  const double area = std::abs(signed_area(outline));
  if (area < 4.0 * pattern_edge * pattern_edge)
    throw InputError("the part encloses almost no area at this edge length; draw it larger or set a smaller edge_length");
  const double estimate = 8.0 * area / (std::sqrt(3.0) * pattern_edge * pattern_edge);
  if (estimate > params::kMaxVertices) throw InputError("the part is too large for the pattern at this edge length");
  try {
    return mesh_polygon(outline, pattern_edge, static_cast<size_t>(estimate + 4.0 * static_cast<double>(outline.size()) + 1000));
  } catch (const std::exception& e) {
    throw InputError(std::string("the part could not be meshed (") + e.what() + "); draw it with a smoother stroke");
  }
}

}  // namespace

PartOperation::PartOperation(Polyline2 stroke, View view, PartKind kind, std::string name)
    : view_(view), kind_(kind), name_(std::move(name)) {
  for (const auto& p : stroke)
    if (!p.allFinite()) throw InputError("the part stroke has a point that is not a finite number");
  stroke_ = remove_duplicates(stroke, 1e-9, false);
  if (stroke_.size() < 2) throw InputError("the part stroke has fewer than two distinct points");
  const auto [i, j] = first_self_intersection(stroke_);
  if (i >= 0)
    throw InputError("the part stroke crosses itself near " +
                     place(intersection_point(stroke_[i], stroke_[i + 1], stroke_[j], stroke_[j + 1])) +
                     "; draw the part's outline as one line that does not fold back");
  size_ = bounding_box(stroke_).diagonal().norm();
}

std::unique_ptr<Operation> PartOperation::from_input(const OpInput& in) {
  params::check_fields(in.params, {"op", "stroke", "view", "kind", "name"}, in.path);
  const auto kind_it = in.params.find("kind");
  if (kind_it == in.params.end()) throw InputError(in.path + ".kind: missing (\"fat\" or \"thin\")");
  if (!kind_it->is_string()) throw InputError(in.path + ".kind: not \"fat\" or \"thin\"");
  const std::string kind_name = kind_it->get<std::string>();
  if (kind_name != "fat" && kind_name != "thin")
    throw InputError(in.path + ".kind: \"" + params::printable_name(kind_name) + "\" is not \"fat\" or \"thin\"");
  std::string name;
  if (const auto it = in.params.find("name"); it != in.params.end()) {
    if (!it->is_string()) throw InputError(in.path + ".name: not a string");
    name = it->get<std::string>();
    if (name.empty() || name.size() > 64) throw InputError(in.path + ".name: empty or longer than 64 bytes");
    for (unsigned char c : name)
      if (c < 0x20 || c == 0x7f) throw InputError(in.path + ".name: \"" + params::printable_name(name) + "\" has a control character");
    if (name == "body") throw InputError(in.path + ".name: \"body\" is the body's own name");
  }
  return std::make_unique<PartOperation>(params::read_stroke(in.params, "stroke", in.path), in.view,
                                         kind_name == "fat" ? PartKind::Fat : PartKind::Thin, std::move(name));
}

void PartOperation::construct(Model& model) {
  if (model.pattern.patches.empty()) throw InputError("part needs a model: the canvas is empty (create one first)");
  std::set<std::string> parts;
  for (const Patch& p : model.pattern.patches) parts.insert(p.part);
  if (name_.empty()) {
    for (int n = 1;; ++n)
      if (!parts.count("part-" + std::to_string(n))) {
        name_ = "part-" + std::to_string(n);
        break;
      }
  } else if (parts.count(name_)) {
    throw InputError("the model has a part named \"" + params::printable_name(name_) + "\" already; name this one otherwise");
  }
  if (kind_ == PartKind::Fat) construct_fat(model);
  else construct_thin(model);
}

PartOperation::Placement PartOperation::place_ends(const Model& model, const SurfaceQuery& seen) const {
  Placement pl;
  pl.h0 = seen.at(stroke_.front());
  pl.h1 = seen.at(stroke_.back());
  const SurfaceHit &h0 = pl.h0, &h1 = pl.h1;
  if (!h0.hit) throw InputError("the part stroke starts off the model at " + place(stroke_.front()) + "; start and end it on the model");
  if (!h1.hit) throw InputError("the part stroke ends off the model at " + place(stroke_.back()) + "; start and end it on the model");
  if (std::all_of(stroke_.begin(), stroke_.end(), [&](const Eigen::Vector2d& q) { return seen.over(q); }))
    throw InputError("the part stroke never leaves the model; draw the part out from the body and back onto it");
  pl.edge = model.edge_length > 0 ? model.edge_length : model.mesh.mean_rest_length();
  pl.body_size = model.size();
  const double edge = pl.edge, body_size = pl.body_size;
  pl.p0 = h0.world;
  pl.p1 = h1.world;
  const Eigen::Vector3d &p0 = pl.p0, &p1 = pl.p1;
  pl.chord = (p1 - p0).norm();
  const double chord = pl.chord;
  const double min_base = std::max(2.0 * edge, 0.03 * body_size);
  if (chord < min_base)
    throw InputError("the part stroke's ends are " + cm(chord) + " apart on the body, too close for a base; at least " +
                     cm(min_base) + " at this model's size and edge length");
  // The part's plane: through both ends, facing the viewer as much as it can (its normal the view
  // direction made orthogonal to the line between them).
  pl.toward = view_.to_world(0, 0, 1) - view_.to_world(0, 0, 0);
  const Eigen::Vector3d& toward = pl.toward;
  pl.e1 = (p1 - p0) / chord;
  const Eigen::Vector3d& e1 = pl.e1;
  Eigen::Vector3d n = toward - toward.dot(e1) * e1;
  if (n.norm() < 0.05)
    throw InputError("the part stroke's ends lie almost one behind the other in this view; draw the part from another side");
  n.normalize();
  pl.n = n;
  pl.e2 = n.cross(e1);
  const Eigen::Vector3d& e2 = pl.e2;
  // The stroke projected onto the plane along the view, in plane coordinates (x along the base, y across).
  Polyline2& flat = pl.flat;
  for (const auto& q : stroke_) {
    const Eigen::Vector3d a = view_.to_world(q.x(), q.y(), 0.0);
    const double t = (p0 - a).dot(n) / toward.dot(n);
    const Eigen::Vector3d x = a + t * toward;
    flat.emplace_back((x - p0).dot(e1), (x - p0).dot(e2));
  }
  flat.front() = {0.0, 0.0};
  flat.back() = {chord, 0.0};
  return pl;
}

void PartOperation::construct_thin(Model& model) {
  const SurfaceQuery seen(model, view_);
  const Placement pl = place_ends(model, seen);
  const double edge = pl.edge, chord = pl.chord;
  const Eigen::Vector3d &p0 = pl.p0, &e1 = pl.e1, &e2 = pl.e2;
  const Polyline2& flat = pl.flat;
  // The base line on the stuffed body: the chord's points seen from the view, on the body's surface.
  const int samples = std::max(8, static_cast<int>(std::ceil(4.0 * chord / edge)));
  std::vector<SurfaceHit> base_hits;
  std::vector<double> base_at{0.0};
  for (int k = 0; k <= samples; ++k) {
    const Eigen::Vector3d x = p0 + (chord * k / samples) * e1;
    const Eigen::Vector2d xy = view_.to_view(x).head<2>();
    SurfaceHit h = seen.at(xy);
    if (!h.hit) throw InputError("the part's base line leaves the model near " + place(xy) + "; put both ends where the body lies between them");
    if (k > 0) base_at.push_back(base_at.back() + (h.world - base_hits.back().world).norm());
    base_hits.push_back(std::move(h));
  }
  const double base_length = base_at.back();
  // The pattern's outline: the projected stroke, its base stretched to the body line's length (the pins
  // then do not stretch it), closed by the straight base; then grown outward by the stuffing's shrink. A
  // stuffed pocket's silhouette is narrower than its pattern by about 0.3 of the part's width on each side
  // (a strip of width W rounds to a tube of 2W/pi; a disc of radius R to 0.763 R): the stroke side moves
  // out by 0.3 x the width (twice the area over the perimeter: a strip's width, a disc's radius), less
  // towards the base's ends, which stay; the fit takes the rest. Counter-clockwise: the front faces the
  // viewer (+n).
  const double stretch = base_length / chord;
  // The hand's jitter low-passed at 0.5% of the stroke's size, as create's target is (its ends stay).
  Polyline2 drawn;
  for (const auto& p : flat) drawn.emplace_back(p.x() * stretch, p.y());
  double width = 0.0;
  Polyline2 stroke_side = pocket_side(drawn, width);
  // A narrow part is meshed finer than the body, so that about five edges span its width (at the body's
  // spacing a bunny's ear is three across and its stuffed tip cannot round), never finer than a third of
  // the body's edge.
  const double pattern_edge = std::clamp(1.6 * width / 5.0, edge / (3.0 * kInflatedSize), edge / kInflatedSize);
  // The base's points on the body, evenly along its line, and in the pattern as far apart as they are on
  // the body, with the cloth's stretch limit as ease (each base edge its 3D chord, 3% longer): the body
  // under the base may itself stretch up to that limit later (its own equilibrium, a cut, a pull), and the
  // pins then still stretch no base edge past it.
  auto body_point = [&](double at) {
    const double s = std::clamp(at, 0.0, base_length);
    size_t seg = 0;
    while (seg + 2 < base_at.size() && base_at[seg + 1] < s) ++seg;
    const double span = base_at[seg + 1] - base_at[seg];
    const double f = span > 0 ? (s - base_at[seg]) / span : 0.0;
    const Eigen::Vector3d x = (1.0 - f) * base_hits[seg].world + f * base_hits[seg + 1].world;
    const SurfaceHit h = seen.at(view_.to_view(x).head<2>());
    return h.hit ? h : base_hits[f < 0.5 ? seg : seg + 1];
  };
  const int n_base = std::max(2, static_cast<int>(std::ceil(base_length / pattern_edge - 1e-9)));
  std::vector<SurfaceHit> base_on;
  std::vector<double> base_x{0.0};
  for (int k = 0; k <= n_base; ++k) {
    base_on.push_back(k == 0 ? base_hits.front() : k == n_base ? base_hits.back() : body_point(base_length * k / n_base));
    if (k > 0) base_x.push_back(base_x.back() + 1.03 * (base_on[k].world - base_on[k - 1].world).norm());
  }
  const double pattern_base = base_x.back();
  for (auto& p : stroke_side) p.x() *= pattern_base / base_length;
  stroke_side.back() = {pattern_base, 0.0};
  Polyline2 outline = resample_open(stroke_side, pattern_edge);
  for (int k = n_base - 1; k >= 1; --k) outline.emplace_back(base_x[k], 0.0);
  bool reversed = false;
  const PlanarMesh pm = mesh_part(outline, pattern_edge, reversed);
  front_id_ = model.pattern.next_patch_id;
  back_id_ = front_id_ + 1;
  TwoSided sides = make_two_sided(pm, front_id_, back_id_);
  sides.front.name = name_ + "-front";
  sides.back.name = name_ + "-back";
  sides.front.part = sides.back.part = name_;
  const std::vector<int32_t> rim = sides.rim;
  const int32_t offset = model.pattern.num_vertices3d();
  // 3D: the part flat in its plane where the stroke was drawn; the base on the body, held.
  std::vector<Eigen::Vector3d> world(static_cast<size_t>(sides.num_vertices3d));
  for (size_t i = 0; i < pm.vertices.size(); ++i) {
    const Eigen::Vector2d& uv = pm.vertices[i];
    world[i] = world[sides.back_v3[i]] = p0 + (uv.x() / stretch) * e1 + uv.y() * e2;
  }
  std::vector<std::pair<double, Attachment>> held;  // by place along the base
  std::vector<int32_t> base_vertices;
  for (int32_t v : rim) {
    const Eigen::Vector2d& uv = pm.vertices[v];
    if (uv.y() != 0.0) continue;  // the base is exactly y = 0 (its points, and any the mesher added between)
    base_vertices.push_back(v);
    const auto at = std::lower_bound(base_x.begin(), base_x.end(), uv.x());
    SurfaceHit on;
    if (at != base_x.end() && *at == uv.x()) {
      on = base_on[static_cast<size_t>(at - base_x.begin())];
    } else {  // a point the mesher added: between its neighbours on the body
      const size_t k = std::clamp<size_t>(static_cast<size_t>(at - base_x.begin()), 1, base_x.size() - 1);
      const double f = (uv.x() - base_x[k - 1]) / (base_x[k] - base_x[k - 1]);
      const Eigen::Vector3d x = (1.0 - f) * base_on[k - 1].world + f * base_on[k].world;
      const SurfaceHit h = seen.at(view_.to_view(x).head<2>());
      on = h.hit ? h : base_on[f < 0.5 ? k - 1 : k];
    }
    Attachment a;
    a.vertex = offset + v;
    a.on = model.mesh.tri[on.face];
    a.weights = on.weights;
    a.part = name_;
    held.push_back({uv.x(), a});
  }
  if (base_vertices.size() < 2) throw InputError("the part could not be meshed along its base; draw it larger");
  std::sort(held.begin(), held.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  // The pocket's two seams meet at the base's ends: one closes it round the stroke, one is the base,
  // which the sewer leaves open and closes as the part is sewn on (docs/ops/print.md).
  const int32_t end0 = held.front().second.vertex - offset, end1 = held.back().second.vertex - offset;
  append_two_sided(model.pattern, std::move(sides), pm.vertices, {model.pattern.next_seam_id, model.pattern.next_seam_id + 1},
                   {end0, end1});
  const int32_t n_body = model.mesh.num_vertices();
  const std::vector<float> stress = std::move(model.mesh.face_stress);
  std::vector<Eigen::Vector3d> all(static_cast<size_t>(n_body) + world.size());
  for (int32_t v = 0; v < n_body; ++v) all[v] = model.world(v);
  for (size_t v = 0; v < world.size(); ++v) all[n_body + v] = world[v];
  const int32_t old_faces = model.mesh.num_faces();
  model.mesh.x.resize(all.size());
  model.mesh.y.resize(all.size());
  model.mesh.z.resize(all.size());
  for (size_t v = 0; v < all.size(); ++v) model.set_world(static_cast<int32_t>(v), all[v]);
  for (auto& [at, a] : held) model.attachments.push_back(std::move(a));
  model.compile();
  model.follow_attachments();
  // The body's faces are as they were (the part's come after them): the body keeps its stress.
  model.mesh.face_origin.assign(static_cast<size_t>(model.mesh.num_faces()), -1);
  for (int32_t f = 0; f < old_faces; ++f) model.mesh.face_origin[f] = f;
  model.mesh.face_stress = stress;

  start_fit(model, base_vertices, reversed, /*two_way=*/true);
}

void PartOperation::start_fit(Model& model, const std::vector<int32_t>& base_vertices, bool reversed, bool two_way) {
  // The front's rim from one end of the base round the stroke to the other, the base held, the back the
  // front's mirror; the target the stroke in the run's order.
  const Patch& front = model.pattern.patch(front_id_);
  const auto loops = front.boundary_loops();
  const std::vector<int32_t>& loop = loops.front();
  const size_t m = loop.size();
  std::vector<uint8_t> on_base(static_cast<size_t>(front.num_vertices()), 0);
  for (int32_t v : base_vertices) on_base[v] = 1;
  size_t start = 0;  // the base vertex after which the stroke side begins
  for (size_t k = 0; k < m; ++k)
    if (on_base[loop[k]] && !on_base[loop[(k + 1) % m]]) start = k;
  fit::FitRun run;
  run.patch = front_id_;
  run.mirror_patch = back_id_;
  run.closed = false;
  for (size_t j = 0; j <= m; ++j) {
    const int32_t v = loop[(start + j) % m];
    run.vertices.push_back(v);
    if (j > 0 && on_base[v]) break;
  }
  Polyline2 target = stroke_;
  if (reversed) std::reverse(target.begin(), target.end());
  fit::FitParams params;
  params.remesh_below = 0.0;  // a step that cannot be applied ends the fit
  params.two_way = two_way;
  fitter_.emplace(target, false, view_, params, size_);
  fitter_->set_run(model, std::move(run));
}

FitStatus PartOperation::fit(Model& model) {
  // Converged when the fitter is, or when it stopped with the silhouette within 2% of the stroke's size
  // of it on average and 5% everywhere (docs/ops/part.md).
  FitStatus st = fitter_->step(model);
  if (st.done && !st.converged) {
    if (st.error_mean < 0.02 * size_ && st.error_max < 0.05 * size_) {
      st.converged = true;
      st.note.clear();
    } else {
      st.note = "the part's silhouette stays up to " + cm(st.error_max) + " from its stroke (" + st.note + ")";
    }
  }
  return st;
}

std::array<PartCandidate, 2> part_candidates(const Model& model, const Polyline2& stroke, const View& view,
                                             const std::string& name, const RunOptions& options) {
  std::array<PartCandidate, 2> out;
  out[0].kind = PartKind::Fat;
  out[1].kind = PartKind::Thin;
  auto build = [&](PartCandidate& c) {
    try {
      Model copy = model;
      PartOperation op(stroke, view, c.kind, name);
      c.report = run_operation(copy, op, options);
      c.model = std::move(copy);
    } catch (const InputError& e) {
      c.refused = e.what();
    }
  };
  par::beside([&] { build(out[0]); }, [&] { build(out[1]); });
  return out;
}

void register_part(OperationRegistry& registry) {
  using On = Refusal::On;
  registry.add("part", "a stroke from the model out and back onto it: a thin part attached along its base, or a fat part sewn in",
               &PartOperation::from_input,
               {
                   {On::Model, R"({"kind": "thin"})", "stroke: missing"},
                   {On::Model, R"({"stroke": [[-1.5, 2.5], [0, 8], [1.5, 2.5]]})", "kind: missing"},
                   {On::Model, R"({"stroke": [[-1.5, 2.5], [0, 8], [1.5, 2.5]], "kind": "round"})", "is not \"fat\" or \"thin\""},
                   {On::Model, R"({"stroke": [[-1.5, 2.5], [0, 8], [1.5, 2.5]], "kind": "thin", "name": ""})", "name: empty"},
                   {On::Model, R"({"stroke": [[-1.5, 2.5], [0, 8], [1.5, 2.5]], "kind": "thin", "bogus": 1})", "bogus: unknown field"},
                   {On::Model, R"({"stroke": [[-20, 20], [0, 8], [1.5, 2.5]], "kind": "thin"})", "starts off the model"},
                   {On::Model, R"({"stroke": [[-1.5, 2.5], [0, 8], [20, 20]], "kind": "thin"})", "ends off the model"},
                   {On::Model, R"({"stroke": [[0, 2.5], [0, 8], [0.05, 2.5]], "kind": "thin"})", "too close for a base"},
                   {On::Model, R"({"stroke": [[-1.5, 2.5], [2, 8], [-2, 8], [1.5, 2.5]], "kind": "thin"})", "crosses itself"},
                   {On::EmptyCanvas, R"({"stroke": [[-1.5, 2.5], [0, 8], [1.5, 2.5]], "kind": "thin"})", "canvas is empty"},
               });
}

}  // namespace plushie::ops

namespace plushie::ops {

namespace {

// The width of a part's outline (the stroke closed by its base from (chord, 0) to (0, 0)) a quarter of the
// chord out from the base: where its two sides are there. The chord when the line meets no side twice.
double width_near_base(const Polyline2& flat, double chord) {
  double mean_y = 0.0;
  for (const auto& p : flat) mean_y += p.y();
  const double y = (mean_y >= 0 ? 1.0 : -1.0) * 0.25 * chord;
  double lo = INFINITY, hi = -INFINITY;
  for (size_t k = 0; k + 1 < flat.size(); ++k) {
    const Eigen::Vector2d a = flat[k], b = flat[k + 1];
    if ((a.y() - y) * (b.y() - y) > 0 || a.y() == b.y()) continue;
    const double x = a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  return hi > lo ? hi - lo : chord;
}

}  // namespace

void PartOperation::construct_fat(Model& model) {
  const SurfaceQuery seen(model, view_);
  const Placement pl = place_ends(model, seen);
  const double edge = pl.edge, chord = pl.chord;
  const Eigen::Vector3d &p0 = pl.p0, &e1 = pl.e1, &e2 = pl.e2;
  // The body's normal under the base (its ends' faces and its middle's), across the base line.
  auto face_normal = [&](int32_t f) {
    const auto& t = model.mesh.tri[f];
    return Eigen::Vector3d((model.world(t[1]) - model.world(t[0])).cross(model.world(t[2]) - model.world(t[0])).normalized());
  };
  Eigen::Vector3d nb = face_normal(pl.h0.face) + face_normal(pl.h1.face);
  const Eigen::Vector3d m = 0.5 * (pl.p0 + pl.p1);
  if (const SurfaceHit hm = seen.at(view_.to_view(m).head<2>()); hm.hit) nb += face_normal(hm.face);
  nb -= nb.dot(e1) * e1;
  if (!(nb.norm() > 1e-6)) throw InputError("the body under the part's base is too folded to open a fat part there");
  nb.normalize();
  const Eigen::Vector3d e3 = nb.cross(e1);  // across the base, along the body
  // The elliptic base: its long axis the chord, its short axis half the stroke's width a quarter of the
  // chord out from the base, within 0.4 and 1 times the long one.
  const double a = 0.5 * chord;
  const double b = std::clamp(0.5 * width_near_base(pl.flat, chord), 0.4 * a, a);
  const double reach = std::max(a, b);

  // The hole: each body vertex's side of the ellipse's cylinder along the body's normal, on the near side
  // only, pushed a quarter edge off it as the cut's are. Thin parts' vertices stay.
  std::set<std::string> thin_parts;
  for (const Attachment& at : model.attachments) thin_parts.insert(at.part);
  const int32_t nv = model.mesh.num_vertices();
  std::vector<uint8_t> keep(static_cast<size_t>(nv), 0);
  for (const Patch& p : model.pattern.patches)
    if (thin_parts.count(p.part))
      for (int32_t i = 0; i < p.num_vertices(); ++i) keep[p.vertex3d(i)] = 1;
  std::vector<double> sides(static_cast<size_t>(nv));
  int removed = 0;
  for (int32_t v = 0; v < nv; ++v) {
    const Eigen::Vector3d d = model.world(v) - m;
    const double u = d.dot(e1) / a, w = d.dot(e3) / b, h = d.dot(nb);
    double side = (keep[v] || h < -reach) ? reach : (std::sqrt(u * u + w * w) - 1.0) * std::min(a, b);
    if (std::abs(side) < 0.25 * edge) side = side < 0 ? -0.25 * edge : 0.25 * edge;
    sides[v] = side;
    removed += side < 0;
  }
  for (const Attachment& at : model.attachments)
    for (int32_t v : at.on)
      if (sides[v] < 0)
        throw InputError("the fat part's base covers the base of the thin part \"" + params::printable_name(at.part) +
                         "\"; put it beside that part");
  if (removed == 0) throw InputError("the fat part's base is too small to open the body at this edge length; draw it wider");
  PatternCut cut = cut_pattern(model.pattern, sides);
  std::vector<Eigen::Vector3d> world = carried_positions(cut, model);
  const int32_t n3_cut = cut.pattern.num_vertices3d();

  // The hole's loop: the open edges chained, in the body's boundary direction.
  std::map<int32_t, std::pair<int32_t, double>> next_on_hole;  // 3D a -> (3D b, pattern length)
  for (size_t pi = 0; pi < cut.pattern.patches.size(); ++pi) {
    const Patch& p = cut.pattern.patches[pi];
    for (const auto& [i, j] : cut.open_edges[pi]) next_on_hole[p.vertex3d(i)] = {p.vertex3d(j), (p.uv(j) - p.uv(i)).norm()};
  }
  std::vector<int32_t> loop;
  std::vector<double> loop_len;
  {
    std::set<int32_t> seen_ids;
    int loops = 0;
    for (const auto& [start, unused] : next_on_hole) {
      if (seen_ids.count(start)) continue;
      ++loops;
      for (int32_t v = start; !seen_ids.count(v);) {
        seen_ids.insert(v);
        if (loops == 1) loop.push_back(v);
        const auto it = next_on_hole.find(v);
        if (it == next_on_hole.end())
          throw InputError("the fat part's base would open the body in a pinched shape; put its ends where the body is smooth between them");
        if (loops == 1) loop_len.push_back(it->second.second);
        v = it->second.first;
      }
    }
    if (loops != 1)
      throw InputError("the fat part's base would open the body in " + std::to_string(loops) +
                       " places; put its ends where the body is smooth between them");
  }
  // From the crossing nearest P0: each crossing's place along the loop, in pattern cm.
  size_t i0 = 0;
  for (size_t k = 0; k < loop.size(); ++k)
    if ((world[loop[k]] - p0).norm() < (world[loop[i0]] - p0).norm()) i0 = k;
  std::rotate(loop.begin(), loop.begin() + static_cast<std::ptrdiff_t>(i0), loop.end());
  std::rotate(loop_len.begin(), loop_len.begin() + static_cast<std::ptrdiff_t>(i0), loop_len.end());
  const size_t M = loop.size();
  std::vector<double> at{0.0};
  for (size_t k = 0; k < M; ++k) at.push_back(at.back() + loop_len[k]);
  const double L = at.back(), half = 0.5 * L;
  double shortest = INFINITY;
  for (double l : loop_len) shortest = std::min(shortest, l);
  const double eps = 0.25 * shortest;
  // The part's two sides are one mesh and its mirror, so both halves of the hole (from P0's crossing
  // forward to the loop's middle, and backward) get points at the same places: each half's points, and
  // the other's mirrored, merged where nearer than a quarter of the shortest edge.
  std::vector<double> g;
  for (size_t k = 1; k < M; ++k) g.push_back(at[k] < half ? at[k] : L - at[k]);
  std::sort(g.begin(), g.end());
  std::vector<double> places;
  for (double x : g)
    if (x > eps && x < half - eps && (places.empty() || x - places.back() > eps)) places.push_back(x);
  // The part's pattern: the pocket's stroke side as a thin part's, its base widened to half the hole's
  // length (a tube's flat pattern is half its girth wide), fading to the stroke's own width over 0.6 of
  // the chord; the base's points at the hole's places.
  double width = 0.0;
  Polyline2 side = pocket_side(pl.flat, width);
  const double mid_x = 0.5 * chord, widen = half / chord - 1.0;
  auto widened = [&](const Eigen::Vector2d& p) {
    const double s = 1.0 + widen * std::max(0.0, 1.0 - std::abs(p.y()) / (0.6 * chord));
    return Eigen::Vector2d(mid_x + (p.x() - mid_x) * s, p.y());
  };
  for (auto& p : side) p = widened(p);
  const double x0 = mid_x - 0.5 * half;  // P0's end of the base; P1's at x0 + half
  side.front() = {x0, 0.0};
  side.back() = {x0 + half, 0.0};
  const double pattern_edge = std::clamp(1.6 * width / 5.0, edge / (3.0 * kInflatedSize), edge / kInflatedSize);
  Polyline2 outline = resample_open(side, pattern_edge);
  for (auto it = places.rbegin(); it != places.rend(); ++it) outline.emplace_back(x0 + *it, 0.0);
  bool reversed = false;
  const PlanarMesh pm = mesh_part(outline, pattern_edge, reversed);
  // The base's points as meshed (the mesher may add some between the hole's): each is a place on both
  // halves of the hole.
  std::vector<double> place_x;  // as meshed: the keys the base vertices are found by
  for (const auto& q : pm.vertices)
    if (q.y() == 0.0 && q.x() > x0 && q.x() < x0 + half) place_x.push_back(q.x());
  std::sort(place_x.begin(), place_x.end());
  place_x.erase(std::unique(place_x.begin(), place_x.end()), place_x.end());
  places.clear();
  for (double x : place_x) places.push_back(x - x0);
  // Each place on the loop: an existing crossing within eps, or a point split into its edge.
  std::vector<EdgeSplit> splits(M);
  for (size_t k = 0; k < M; ++k) splits[k] = {loop[k], loop[(k + 1) % M], {}};
  struct Want {
    size_t edge = 0;
    double t = 0.0;
    int32_t id = -1;
  };
  std::set<int32_t> taken{loop[0]};  // each crossing is one base point's at most
  auto want = [&](double s) {
    Want w;
    size_t k = 0;
    while (k + 1 < M && at[k + 1] <= s) ++k;
    for (size_t j : {k, (k + 1) % M})
      if (std::abs((j == 0 && s > half ? L : at[j]) - s) < eps && taken.insert(loop[j]).second) {
        w.id = loop[j];
        return w;
      }
    if (!(loop_len[k] > 0)) {
      w.id = loop[k];
      return w;
    }
    w.edge = k;
    w.t = std::clamp((s - at[k]) / loop_len[k], 1e-6, 1.0 - 1e-6);
    splits[k].at.push_back(w.t);
    return w;
  };
  Want mid = want(half);
  std::vector<Want> front_wants, back_wants;
  for (double x : places) {
    front_wants.push_back(want(x));
    back_wants.push_back(want(L - x));
  }
  std::vector<EdgeSplit> used;
  std::vector<std::pair<size_t, double>> order;  // the split points in split_boundary_edges' numbering
  for (size_t k = 0; k < M; ++k) {
    if (splits[k].at.empty()) continue;
    std::sort(splits[k].at.begin(), splits[k].at.end());
    splits[k].at.erase(std::unique(splits[k].at.begin(), splits[k].at.end()), splits[k].at.end());
    for (double t : splits[k].at) order.push_back({k, t});
    used.push_back(splits[k]);
  }
  auto split_id = [&](const Want& w) {
    if (w.id >= 0) return w.id;
    for (size_t j = 0; j < order.size(); ++j)
      if (order[j].first == w.edge && order[j].second == w.t) return n3_cut + static_cast<int32_t>(j);
    throw std::logic_error("part: a base point was not split into the hole");
  };
  auto refused = [](const std::exception& e) {
    return InputError(std::string("the fat part cannot be sewn into the body there (") + e.what() +
                      "); put its ends where the body is smooth between them");
  };
  SplitEdges split;
  try {
    split = split_boundary_edges(std::move(cut.pattern), used);
  } catch (const std::invalid_argument& e) {
    throw refused(e);
  }
  for (size_t j = 0; j < split.edge_t.size(); ++j) {
    const double t = split.edge_t[j];
    world.push_back((1.0 - t) * world[split.edge_a[j]] + t * world[split.edge_b[j]]);
  }
  const int32_t mid_id = split_id(mid);
  std::vector<int32_t> front_base, back_base;  // per place
  for (size_t j = 0; j < places.size(); ++j) {
    front_base.push_back(split_id(front_wants[j]));
    back_base.push_back(split_id(back_wants[j]));
  }

  // Which 3D vertex each base point is sewn to, on the front's half of the hole and on the back's.
  std::map<double, std::pair<int32_t, int32_t>> base_at_x{{x0, {loop[0], loop[0]}}, {x0 + half, {mid_id, mid_id}}};
  for (size_t j = 0; j < places.size(); ++j) base_at_x[place_x[j]] = {front_base[j], back_base[j]};
  std::vector<int32_t> base_vertex;  // pm vertices on the base
  std::vector<std::pair<int32_t, int32_t>> base_ids(pm.vertices.size(), {-1, -1});
  for (size_t i = 0; i < pm.vertices.size(); ++i) {
    if (pm.vertices[i].y() != 0.0) continue;
    const auto it = base_at_x.find(pm.vertices[i].x());
    if (it == base_at_x.end()) continue;
    base_vertex.push_back(static_cast<int32_t>(i));
    base_ids[i] = it->second;
  }
  if (base_vertex.size() != base_at_x.size()) throw std::logic_error("part: the mesher lost a base point");
  front_id_ = split.pattern.next_patch_id;
  back_id_ = front_id_ + 1;
  const int32_t n3_split = split.pattern.num_vertices3d();
  // The front's base on one half of the hole, the back's on the other; which is which the orientation
  // says (each piece's outline runs against the hole's edge it is sewn to).
  auto make_front = [&](bool swapped) {
    std::vector<int32_t> v3(pm.vertices.size(), -1);
    for (int32_t i : base_vertex) v3[i] = swapped ? base_ids[i].second : base_ids[i].first;
    Patch front = Patch::from_triangles(front_id_, name_ + "-front", pm.vertices, pm.triangles, v3);
    front.part = name_;
    return front;
  };
  bool swapped = false;
  std::optional<SewnPatch> sewn_front;
  try {
    sewn_front = sew_patch(split.pattern, make_front(false));
  } catch (const std::invalid_argument&) {
    swapped = true;
    try {
      sewn_front = sew_patch(split.pattern, make_front(true));
    } catch (const std::invalid_argument& e) {
      throw refused(e);
    }
  }
  const Patch& front = sewn_front->pattern.patches.back();
  std::vector<Eigen::Vector2d> back_uv(pm.vertices.size());
  std::vector<std::array<int32_t, 3>> back_tris;
  for (size_t i = 0; i < pm.vertices.size(); ++i) back_uv[i] = mirrored(pm.vertices[i]);
  for (const auto& t : pm.triangles) back_tris.push_back({t[0], t[2], t[1]});
  const std::vector<uint8_t> front_rim = front.boundary_flags();
  std::vector<int32_t> back_v3(pm.vertices.size(), -1);
  for (size_t i = 0; i < pm.vertices.size(); ++i) {
    if (base_ids[i].first >= 0) back_v3[i] = swapped ? base_ids[i].first : base_ids[i].second;
    else if (front_rim[i]) back_v3[i] = front.vertex3d(static_cast<int32_t>(i));  // the stroke side: the front's
  }
  Patch back = Patch::from_triangles(back_id_, name_ + "-back", back_uv, back_tris, back_v3);
  back.part = name_;
  // 3D: the part flat in its plane, where the stroke was drawn (the base's widening undone).
  auto in_plane = [&](const Eigen::Vector2d& uv) {
    const double s = 1.0 + widen * std::max(0.0, 1.0 - std::abs(uv.y()) / (0.6 * chord));
    return Eigen::Vector3d(p0 + (mid_x + (uv.x() - mid_x) / s) * e1 + uv.y() * e2);
  };
  if (static_cast<int32_t>(world.size()) != n3_split) throw std::logic_error("part: the split points are not all placed");
  for (int32_t i : sewn_front->new_vertices) world.push_back(in_plane(pm.vertices[i]));
  SewnPatch sewn_back;
  try {
    sewn_back = sew_patch(std::move(sewn_front->pattern), std::move(back));
  } catch (const std::invalid_argument& e) {
    throw refused(e);
  }
  for (int32_t i : sewn_back.new_vertices) world.push_back(in_plane(pm.vertices[i]));

  // The body's faces under the kept ones, through both maps; the part's are new.
  Pattern& pattern = sewn_back.pattern;
  std::vector<int32_t> origin = face_origin(model.pattern, cut.patches, split.patches, pattern);
  // Thin parts elsewhere keep their attachments, renumbered.
  std::vector<int32_t> new_vertex(static_cast<size_t>(nv), -1);
  for (int32_t v = 0; v < n3_cut; ++v)
    if (cut.vertex3d_from[v] >= 0) new_vertex[cut.vertex3d_from[v]] = v;
  std::vector<Attachment> attachments;
  for (Attachment at : model.attachments) {
    at.vertex = new_vertex[at.vertex];
    for (int32_t& v : at.on) v = new_vertex[v];
    attachments.push_back(std::move(at));
  }
  const Eigen::Vector3d origin_point = model.origin;
  std::vector<float> stress = std::move(model.mesh.face_stress);
  model.pattern = std::move(pattern);
  model.attachments = std::move(attachments);
  model.mesh = SimMesh{};
  model.origin = origin_point;
  model.mesh.x.resize(world.size());
  model.mesh.y.resize(world.size());
  model.mesh.z.resize(world.size());
  model.mesh.pinned.assign(world.size(), 0);
  for (size_t v = 0; v < world.size(); ++v) model.set_world(static_cast<int32_t>(v), world[v]);
  model.compile();
  model.mesh.face_origin = std::move(origin);
  model.mesh.face_stress = std::move(stress);
  if (const std::string problem = model.validity_problem(); !problem.empty())
    throw std::logic_error("part: the fat part breaks an invariant: " + problem);

  // The fit one way: near its base the stroke runs over the body's own silhouette, where the part's rim
  // meets the hole behind it and cannot follow.
  start_fit(model, base_vertex, reversed, /*two_way=*/false);
}

}  // namespace plushie::ops
