// The part operation (docs/ops/part.md): the stroke's ends placed on the body, the stroke projected onto
// the plane through them that faces the viewer, the part meshed in that plane and added to the model;
// then fitted so that its silhouette in the op's view lies on the stroke. Refusals leave the model as it
// was (the runner works on a copy).
#include "ops/part/part.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/geom/mesher.hpp"
#include "engine/op/params.hpp"
#include "engine/query/surface_query.hpp"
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

double model_size(const Model& model) {
  Eigen::AlignedBox3d box;
  for (int32_t v = 0; v < model.mesh.num_vertices(); ++v) box.extend(model.world(v));
  return box.isEmpty() ? 0.0 : box.diagonal().norm();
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
  if (kind_ == PartKind::Fat)
    throw InputError("fat parts are not built yet (docs/ops/part.md); make this one thin (\"kind\": \"thin\")");
  construct_thin(model);
}

void PartOperation::construct_thin(Model& model) {
  const SurfaceQuery seen(model, view_);
  const SurfaceHit h0 = seen.at(stroke_.front()), h1 = seen.at(stroke_.back());
  if (!h0.hit) throw InputError("the part stroke starts off the model at " + place(stroke_.front()) + "; start and end it on the model");
  if (!h1.hit) throw InputError("the part stroke ends off the model at " + place(stroke_.back()) + "; start and end it on the model");
  const double edge = model.edge_length > 0 ? model.edge_length : model.mesh.mean_rest_length();
  const double body_size = model_size(model);
  const Eigen::Vector3d p0 = h0.world, p1 = h1.world;
  const double chord = (p1 - p0).norm();
  const double min_base = std::max(2.0 * edge, 0.03 * body_size);
  if (chord < min_base)
    throw InputError("the part stroke's ends are " + cm(chord) + " apart on the body, too close for a base; at least " +
                     cm(min_base) + " at this model's size and edge length");
  // The part's plane: through both ends, facing the viewer as much as it can (its normal the view
  // direction made orthogonal to the line between them).
  const Eigen::Vector3d toward = view_.to_world(0, 0, 1) - view_.to_world(0, 0, 0);
  const Eigen::Vector3d e1 = (p1 - p0) / chord;
  Eigen::Vector3d n = toward - toward.dot(e1) * e1;
  if (n.norm() < 0.05)
    throw InputError("the part stroke's ends lie almost one behind the other in this view; draw the part from another side");
  n.normalize();
  const Eigen::Vector3d e2 = n.cross(e1);
  // The stroke projected onto the plane along the view, in plane coordinates (x along the base, y across).
  Polyline2 flat;
  for (const auto& q : stroke_) {
    const Eigen::Vector3d a = view_.to_world(q.x(), q.y(), 0.0);
    const double t = (p0 - a).dot(n) / toward.dot(n);
    const Eigen::Vector3d x = a + t * toward;
    flat.emplace_back((x - p0).dot(e1), (x - p0).dot(e2));
  }
  flat.front() = {0.0, 0.0};
  flat.back() = {chord, 0.0};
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
  Polyline2 drawn;
  for (const auto& p : flat) drawn.emplace_back(p.x() * stretch, p.y());
  const double width0 = 2.0 * std::abs(signed_area(drawn)) / perimeter(drawn);
  drawn = lowpassed(drawn, std::max(0.005 * bounding_box(drawn).diagonal().norm(), 0.1 * width0));
  const double width = 2.0 * std::abs(signed_area(drawn)) / perimeter(drawn);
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
  if (signed_area(outline) < 0) {
    std::reverse(outline.begin(), outline.end());
    reversed = true;
  }
  if (!is_simple_polygon(outline))
    throw InputError("the part stroke folds back over its own base line; draw it out from the body and back");
  const double area = std::abs(signed_area(outline));
  if (area < 4.0 * pattern_edge * pattern_edge)
    throw InputError("the part encloses almost no area at this edge length; draw it larger or set a smaller edge_length");
  PlanarMesh pm;
  try {
    const size_t budget = static_cast<size_t>(std::min<double>(
        params::kMaxVertices, 8.0 * area / (std::sqrt(3.0) * pattern_edge * pattern_edge) + 4.0 * outline.size() + 1000));
    if (8.0 * area / (std::sqrt(3.0) * pattern_edge * pattern_edge) > params::kMaxVertices)
      throw InputError("the part is too large for the pattern at this edge length");
    pm = mesh_polygon(outline, pattern_edge, budget);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string("the part could not be meshed (") + e.what() + "); draw it with a smoother stroke");
  }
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
  if (base_vertices.size() < 2) throw std::logic_error("part: the base lost its points in the mesher");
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

  // The fit: the front's rim from one end of the base round the stroke to the other, the base held, the
  // back the front's mirror; the target the stroke in the run's order.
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
