#include "engine/fit/peeling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

namespace plushie::fit {

double peel_reach(double drag_distance, double edge_length) {
  // Twice the drag: a pulled bump as wide as it is high, so the seam's turn stays gentle.
  return std::max(4.0 * edge_length, 2.0 * drag_distance);
}

double peel_weight(double distance, double reach) {
  if (reach <= 0 || distance >= reach) return 0.0;
  const double t = distance / reach;
  return (1.0 - t * t) * (1.0 - t * t);
}

PeelingEdit::PeelingEdit(const Model& start, int32_t vertex3d, const Eigen::Vector3d& tangent, double reach,
                         Relaxers* relaxers)
    : reach_(reach) {
  const Pattern& pat = start.pattern;
  // The seams' lines in 3D: consecutive vertices of a side are joined, at their length in the pattern.
  std::unordered_map<int32_t, std::vector<std::pair<int32_t, double>>> graph;
  for (const Seam& seam : pat.seams) {
    const Patch& p = pat.patch(seam.sides[0].patch);
    const auto& vs = seam.sides[0].vertices;
    for (size_t k = 0; k + 1 < vs.size(); ++k) {
      const int32_t a = p.vertex3d(vs[k]), b = p.vertex3d(vs[k + 1]);
      const double len = (p.uv(vs[k + 1]) - p.uv(vs[k])).norm();
      graph[a].push_back({b, len});
      graph[b].push_back({a, len});
    }
  }
  // Distances along the seams from the grabbed vertex, as far as the reach (Dijkstra).
  std::unordered_map<int32_t, double> dist;
  using Item = std::pair<double, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[vertex3d] = 0.0;
  queue.push({0.0, vertex3d});
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    const auto it = graph.find(v);
    if (it == graph.end()) continue;
    for (const auto& [w, len] : it->second) {
      const double nd = d + len;
      if (nd >= reach) continue;
      const auto found = dist.find(w);
      if (found == dist.end() || nd < found->second) {
        dist[w] = nd;
        queue.push({nd, w});
      }
    }
  }
  std::vector<uint8_t> held(static_cast<size_t>(std::max(0, pat.num_vertices3d())), 0);
  for (const Attachment& a : start.attachments)
    if (a.vertex >= 0 && a.vertex < static_cast<int32_t>(held.size())) held[a.vertex] = 1;
  std::vector<int32_t> dart_patches;
  for (const Seam& seam : pat.seams)
    if (seam.kind == SeamKind::Dart) dart_patches.push_back(seam.sides[0].patch);

  std::vector<std::pair<double, PeeledVertex>> found;
  for (const Patch& p : pat.patches) {
    for (const auto& loop : p.boundary_loops()) {
      const size_t n = loop.size();
      for (size_t j = 0; j < n; ++j) {
        const int32_t q = loop[j], v3 = p.vertex3d(q);
        const auto it = dist.find(v3);
        if (it == dist.end() || held[v3]) continue;
        const double w = peel_weight(it->second, reach);
        if (w <= 0.0) continue;
        const int32_t prev = loop[(j + n - 1) % n], next = loop[(j + 1) % n];
        PeeledVertex pv;
        pv.patch = p.id;
        pv.vertex = q;
        pv.weight = w;
        const Eigen::Vector2d t = p.uv(next) - p.uv(prev);
        if (t.norm() == 0.0) continue;
        pv.along = t.normalized();
        pv.out = Eigen::Vector2d(pv.along.y(), -pv.along.x());  // the material is on the loop's left
        // "Along" means the same 3D direction on every copy: the way the loop runs there in 3D, against
        // the seam's tangent at the grabbed vertex.
        const Eigen::Vector3d forward = start.world(p.vertex3d(next)) - start.world(p.vertex3d(prev));
        if (forward.dot(tangent) < 0) pv.along = -pv.along;
        found.push_back({it->second, pv});
      }
    }
  }
  std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : a.second.patch < b.second.patch;
  });
  for (auto& [d, pv] : found) peeled_.push_back(pv);
  for (size_t k = 0; k < peeled_.size(); ++k) {
    Touched& t = touched_[peeled_[k].patch];
    t.peeled.push_back(k);
  }
  for (auto& [id, t] : touched_)
    for (size_t k : t.peeled) t.by_vertex[peeled_[k].vertex] = k;
  // The seams whose two sides both move and do not mirror each other get their side 1 balanced: its
  // peeled vertices (not its ends) and their outward share.
  start_seams_ = pat.seams;
  for (size_t si = 0; si < pat.seams.size(); ++si) {
    const Seam& seam = pat.seams[si];
    const auto t0 = touched_.find(seam.sides[0].patch), t1 = touched_.find(seam.sides[1].patch);
    if (t0 == touched_.end() || t1 == touched_.end() || seam.sides[1].vertices.size() < 3) continue;
    std::vector<std::pair<int32_t, Eigen::Vector2d>> shares;
    const auto& vs = seam.sides[1].vertices;
    for (size_t i = 1; i + 1 < vs.size(); ++i) {
      const auto it = t1->second.by_vertex.find(vs[i]);
      if (it != t1->second.by_vertex.end()) shares.push_back({vs[i], peeled_[it->second].weight * peeled_[it->second].out});
    }
    if (!shares.empty()) balanced_.push_back({si, std::move(shares)});
  }
  for (auto& [id, t] : touched_) {
    const Patch& p = pat.patch(id);
    t.uv0 = p.all_uv();
    t.may_touch = std::find(dart_patches.begin(), dart_patches.end(), id) != dart_patches.end();
    if (relaxers)
      if (const auto it = relaxers->find(id); it != relaxers->end()) t.relaxer = it->second;
    if (!t.relaxer) t.relaxer = std::make_shared<const LaplacianRelaxer>(p.num_vertices(), p.triangles(), p.boundary_flags());
    if (relaxers) (*relaxers)[id] = t.relaxer;
  }
}

std::string PeelingEdit::apply(Pattern& out, double along, double outward) const {
  std::map<int32_t, std::vector<Eigen::Vector2d>> moved;
  for (const auto& [id, t] : touched_) {
    std::vector<Eigen::Vector2d> uv = t.uv0;
    for (size_t k : t.peeled) {
      const PeeledVertex& pv = peeled_[k];
      uv[pv.vertex] += pv.weight * (along * pv.along + outward * pv.out);
    }
    moved[id] = std::move(uv);
  }
  // Both sides of a seam moved by the same amount in their own frames grow alike only where they curve
  // alike (a mirrored pair); elsewhere (a cut's cap against the body) side 1's outward share is scaled
  // until its length is side 0's again (secant steps), its ends left where they are.
  auto length = [&](const SeamSide& side) {
    const auto it = moved.find(side.patch);
    double len = 0.0;
    for (size_t i = 1; i < side.vertices.size(); ++i) {
      const int32_t a = side.vertices[i - 1], b = side.vertices[i];
      const Eigen::Vector2d pa = it != moved.end() ? it->second[a] : start_uv(out, side.patch, a);
      const Eigen::Vector2d pb = it != moved.end() ? it->second[b] : start_uv(out, side.patch, b);
      len += (pb - pa).norm();
    }
    return len;
  };
  for (const auto& balanced : balanced_) {
    // Not structured bindings: clang 14 cannot capture them in the lambdas below.
    const Seam& seam = start_seams_[balanced.first];
    const auto& shares = balanced.second;
    auto& uv = moved.at(seam.sides[1].patch);
    const double target = length(seam.sides[0]);
    auto set_scale = [&](double scale) {
      for (const auto& [vertex, out_move] : shares) uv[vertex] = base_of(seam.sides[1].patch, vertex, along, outward) + (scale - 1.0) * outward * out_move;
    };
    auto mismatch = [&](double scale) {
      set_scale(scale);
      return length(seam.sides[1]) - target;
    };
    double a0 = 1.0, f0 = mismatch(a0);
    if (std::abs(f0) <= 1e-4 * target) continue;
    double a1 = 1.1, f1 = mismatch(a1);
    for (int k = 0; k < 8 && std::abs(f1) > 1e-4 * target && f1 != f0; ++k) {
      const double a2 = std::clamp(a1 - f1 * (a1 - a0) / (f1 - f0), -2.0, 4.0);
      a0 = a1, f0 = f1;
      a1 = a2, f1 = mismatch(a1);
    }
    set_scale(a1);
  }
  for (auto& [id, uv] : moved) touched_.at(id).relaxer->relax(touched_.at(id).uv0, uv);
  // Checked on a copy of each piece, so `out` stays as it was when one would break.
  std::vector<Patch> pieces;
  for (auto& [id, uv] : moved) {
    Patch p = out.patch(id);
    p.set_all_uv(uv);
    if (const std::string why = p.validity_problem(touched_.at(id).may_touch); !why.empty())
      return "piece " + std::to_string(id) + " (" + p.name + ") would not be cuttable: " + why;
    pieces.push_back(std::move(p));
  }
  for (Patch& p : pieces) out.patch(p.id) = std::move(p);
  return "";
}

Eigen::Vector2d PeelingEdit::start_uv(const Pattern& out, int32_t patch, int32_t vertex) const {
  const auto it = touched_.find(patch);
  return it != touched_.end() ? it->second.uv0[vertex] : out.patch(patch).uv(vertex);
}

Eigen::Vector2d PeelingEdit::base_of(int32_t patch, int32_t vertex, double along, double outward) const {
  const Touched& t = touched_.at(patch);
  Eigen::Vector2d p = t.uv0[vertex];
  const auto it = t.by_vertex.find(vertex);
  if (it != t.by_vertex.end()) {
    const PeeledVertex& pv = peeled_[it->second];
    p += pv.weight * (along * pv.along + outward * pv.out);
  }
  return p;
}

}  // namespace plushie::fit
