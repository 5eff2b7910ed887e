#include "engine/surgery/relocate.hpp"

#include <stdexcept>

#include "engine/core/parallel.hpp"
#include "engine/geom/triangle_locator.hpp"

namespace plushie {

Relocation relocate(const std::vector<Eigen::Vector2d>& old_uv, const std::vector<std::array<int32_t, 3>>& old_tris,
                    const std::vector<Eigen::Vector2d>& points, const std::vector<std::array<int32_t, 3>>& triangles,
                    double cell) {
  for (const auto& p : points)
    if (!p.allFinite()) throw std::invalid_argument("relocate: a point is not finite");
  for (const auto& p : old_uv)
    if (!p.allFinite()) throw std::invalid_argument("relocate: an old vertex is not finite");
  if (old_tris.empty()) throw std::invalid_argument("relocate: the old patch has no triangles");
  const TriangleLocator locator(old_uv, old_tris, cell);
  Relocation out;
  const int32_t n = static_cast<int32_t>(points.size());
  out.triangle.resize(points.size());
  out.weights.resize(points.size());
  par::parallel_for(0, n, 1024, [&](const par::Range& r) {
    for (int32_t i = r.begin(); i != r.end(); ++i) {
      const auto hit = locator.locate(points[i]);
      out.triangle[i] = hit.triangle;
      out.weights[i] = hit.weights;
    }
  });
  out.under.resize(triangles.size());
  par::parallel_for(0, static_cast<int32_t>(triangles.size()), 1024, [&](const par::Range& r) {
    for (int32_t j = r.begin(); j != r.end(); ++j) {
      const auto& t = triangles[j];
      out.under[j] = locator.locate((points[t[0]] + points[t[1]] + points[t[2]]) / 3.0).triangle;
    }
  });
  return out;
}

Eigen::Vector3d world_on(const Model& model, const Patch& patch, const std::array<int32_t, 3>& old_triangle,
                         const Eigen::Vector3d& weights) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int c = 0; c < 3; ++c) p += weights[c] * model.world(patch.vertex3d(old_triangle[c]));
  return p;
}

std::map<int32_t, int32_t> first_faces(const Pattern& pattern) {
  std::map<int32_t, int32_t> out;
  int32_t offset = 0;
  for (const Patch& p : pattern.patches) {
    out[p.id] = offset;
    offset += p.num_triangles();
  }
  return out;
}

std::vector<int32_t> face_origin(const Pattern& old, const std::vector<PatchMap>& cut, const std::vector<PatchMap>& split,
                                 const Pattern& now) {
  const std::map<int32_t, int32_t> old_face_start = first_faces(old);
  std::vector<int32_t> origin;
  for (size_t pi = 0; pi < now.patches.size(); ++pi) {
    if (pi >= cut.size() || pi >= split.size()) {
      origin.insert(origin.end(), static_cast<size_t>(now.patches[pi].num_triangles()), -1);
      continue;
    }
    const int32_t start = old_face_start.at(cut[pi].old_id);
    for (int32_t t : split[pi].triangle_from) origin.push_back(start + cut[pi].triangle_from[t]);
  }
  return origin;
}

}  // namespace plushie
