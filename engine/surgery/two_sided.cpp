#include "engine/surgery/two_sided.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"

namespace plushie {

TwoSided make_two_sided(const PlanarMesh& pm, int32_t front_id, int32_t back_id) {
  const int32_t n = static_cast<int32_t>(pm.vertices.size());
  TwoSided s;
  std::vector<int32_t> front_v3(n);
  std::iota(front_v3.begin(), front_v3.end(), 0);
  std::vector<Eigen::Vector2d> back_uv(n);
  for (int32_t i = 0; i < n; ++i) back_uv[i] = mirrored(pm.vertices[i]);
  std::vector<std::array<int32_t, 3>> back_tris;
  back_tris.reserve(pm.triangles.size());
  for (const auto& t : pm.triangles) back_tris.push_back({t[0], t[2], t[1]});
  // The two sides' OpenMesh meshes are built at once (a large patch takes a while on one core); the
  // back's 3D vertices, which need the front's rim, are set afterwards.
  par::beside([&] { s.back = Patch::from_triangles(back_id, "back", back_uv, back_tris, front_v3); },
              [&] { s.front = Patch::from_triangles(front_id, "front", pm.vertices, pm.triangles, front_v3); });
  const auto loops = s.front.boundary_loops();
  if (loops.size() != 1)
    throw InputError("the stroke's region falls apart into " + std::to_string(loops.size()) +
                     " outlines at this edge length; draw it wider or set a smaller edge_length");
  s.rim = loops[0];
  const std::vector<uint8_t> on_rim = s.front.boundary_flags();
  s.back_v3.resize(n);
  s.num_vertices3d = n;
  for (int32_t i = 0; i < n; ++i) {
    s.back_v3[i] = on_rim[i] ? i : s.num_vertices3d++;
    s.back.set_vertex3d(i, s.back_v3[i]);
  }
  return s;
}

namespace {

// The rim split into two seams at its highest and lowest points in v, so each is an open run; back
// vertex i sews to front vertex i.
std::array<Seam, 2> rim_seams(const std::vector<int32_t>& rim, const std::vector<Eigen::Vector2d>& uv, int32_t front_id,
                              int32_t back_id, std::array<int32_t, 2> seam_ids, std::array<int32_t, 2> split_at = {-1, -1}) {
  size_t top = 0, bottom = 0;
  for (size_t k = 0; k < rim.size(); ++k) {
    if (uv[rim[k]].y() > uv[rim[top]].y()) top = k;
    if (uv[rim[k]].y() < uv[rim[bottom]].y()) bottom = k;
  }
  if (split_at[0] >= 0 && split_at[1] >= 0) {
    const auto a = std::find(rim.begin(), rim.end(), split_at[0]), b = std::find(rim.begin(), rim.end(), split_at[1]);
    if (a == rim.end() || b == rim.end() || a == b) throw std::logic_error("append_two_sided: the rim's split points are not two rim vertices");
    top = static_cast<size_t>(a - rim.begin());
    bottom = static_cast<size_t>(b - rim.begin());
  }
  if (top == bottom) bottom = (top + rim.size() / 2) % rim.size();
  auto run = [&](size_t from, size_t to) {
    std::vector<int32_t> r;
    for (size_t k = from;; k = (k + 1) % rim.size()) {
      r.push_back(rim[k]);
      if (k == to) break;
    }
    return r;
  };
  std::array<Seam, 2> out;
  int which = 0;
  for (auto [from, to] : {std::pair{top, bottom}, std::pair{bottom, top}}) {
    Seam& s = out[which];
    s.id = seam_ids[which++];
    s.kind = SeamKind::Seam;
    s.sides[0] = {front_id, run(from, to)};
    s.sides[1] = {back_id, run(from, to)};
  }
  return out;
}

}  // namespace

void append_two_sided(Pattern& pattern, TwoSided sides, const std::vector<Eigen::Vector2d>& uv,
                      std::array<int32_t, 2> seam_ids, std::array<int32_t, 2> split_at) {
  const int32_t offset = pattern.num_vertices3d();
  for (const Patch& p : pattern.patches)
    if (p.id == sides.front.id || p.id == sides.back.id)
      throw std::logic_error("append_two_sided: patch id " + std::to_string(p.id) + " is taken");
  for (const Seam& s : pattern.seams)
    if (s.id == seam_ids[0] || s.id == seam_ids[1])
      throw std::logic_error("append_two_sided: seam id " + std::to_string(s.id) + " is taken");
  for (int32_t i = 0; i < sides.front.num_vertices(); ++i) {
    sides.front.set_vertex3d(i, sides.front.vertex3d(i) + offset);
    sides.back.set_vertex3d(i, sides.back.vertex3d(i) + offset);
  }
  for (Seam& s : rim_seams(sides.rim, uv, sides.front.id, sides.back.id, seam_ids, split_at)) pattern.seams.push_back(std::move(s));
  pattern.next_patch_id = std::max({pattern.next_patch_id, sides.front.id + 1, sides.back.id + 1});
  pattern.next_seam_id = std::max({pattern.next_seam_id, seam_ids[0] + 1, seam_ids[1] + 1});
  pattern.patches.push_back(std::move(sides.front));
  pattern.patches.push_back(std::move(sides.back));
}

void install_two_sided(Model& model, TwoSided sides, const std::vector<Eigen::Vector2d>& uv,
                       const std::vector<Eigen::Vector3d>& world, std::array<int32_t, 2> seam_ids) {
  Pattern& pattern = model.pattern;
  const int32_t front_id = sides.front.id, back_id = sides.back.id;
  for (const Patch& p : pattern.patches)
    if (p.id != front_id && p.id != back_id)
      throw std::logic_error("install_two_sided: the model holds patch " + std::to_string(p.id) +
                             " besides the pillow's own");
  std::erase_if(pattern.seams, [&](const Seam& s) { return s.id == seam_ids[0] || s.id == seam_ids[1]; });
  std::erase_if(pattern.patches, [&](const Patch& p) { return p.id == front_id || p.id == back_id; });
  for (Seam& s : rim_seams(sides.rim, uv, front_id, back_id, seam_ids)) pattern.seams.push_back(std::move(s));
  pattern.patches.push_back(std::move(sides.front));
  pattern.patches.push_back(std::move(sides.back));

  SimMesh& m = model.mesh;
  m.x.assign(world.size(), 0.f);
  m.y.assign(world.size(), 0.f);
  m.z.assign(world.size(), 0.f);
  for (size_t v = 0; v < world.size(); ++v) model.set_world(static_cast<int32_t>(v), world[v]);
  model.compile();
}

Model flat_pillow(const Polyline2& outline, double edge_length, const View& view) {
  const PlanarMesh pm = mesh_polygon(resample_closed(outline, edge_length, 12), edge_length);
  Model model;
  model.edge_length = edge_length;
  model.pattern.next_patch_id = 2;
  model.pattern.next_seam_id = 3;
  TwoSided sides = make_two_sided(pm, 0, 1);
  const Eigen::Vector2d c = bounding_box(outline).center();
  model.origin = view.to_world(c.x(), c.y(), 0.0);
  std::vector<Eigen::Vector3d> flat(sides.num_vertices3d);
  for (size_t i = 0; i < pm.vertices.size(); ++i)
    flat[i] = flat[sides.back_v3[i]] = view.to_world(pm.vertices[i].x(), pm.vertices[i].y(), 0.0);
  install_two_sided(model, std::move(sides), pm.vertices, flat, {1, 2});
  return model;
}

}  // namespace plushie
