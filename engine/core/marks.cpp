#include "engine/core/marks.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <tuple>

namespace plushie {

std::vector<Mark> attachment_marks(const Model& model) {
  std::vector<Mark> out;
  if (model.attachments.empty()) return out;
  // Each pattern triangle by its sorted 3D vertices: its patch and its corners' pattern vertices.
  struct Where {
    size_t patch;
    std::array<int32_t, 3> v3, corner;
  };
  std::map<std::array<int32_t, 3>, Where> triangle_at;
  for (size_t pi = 0; pi < model.pattern.patches.size(); ++pi) {
    const Patch& p = model.pattern.patches[pi];
    for (const auto& t : p.triangles()) {
      Where w{pi, {p.vertex3d(t[0]), p.vertex3d(t[1]), p.vertex3d(t[2])}, t};
      std::array<int32_t, 3> key = w.v3;
      std::sort(key.begin(), key.end());
      triangle_at.emplace(key, w);
    }
  }
  Mark current;
  auto flush = [&] {
    if (current.points.size() >= 2) out.push_back(current);
    current.points.clear();
  };
  for (const Attachment& a : model.attachments) {
    std::array<int32_t, 3> key = a.on;
    std::sort(key.begin(), key.end());
    const auto it = triangle_at.find(key);
    if (it == triangle_at.end()) continue;
    const Where& w = it->second;
    const Patch& p = model.pattern.patches[w.patch];
    if (p.part == a.part) continue;
    Eigen::Vector2d uv = Eigen::Vector2d::Zero();
    for (int c = 0; c < 3; ++c) {
      int k = 0;
      while (w.v3[k] != a.on[c]) ++k;
      uv += a.weights[c] * p.uv(w.corner[k]);
    }
    if (current.patch != p.id || current.part != a.part) {  // across a seam the base goes on on another piece
      flush();
      current.patch = p.id;
      current.part = a.part;
    }
    current.points.push_back(uv);
  }
  flush();
  return out;
}

}  // namespace plushie
