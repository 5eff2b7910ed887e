#include "engine/core/pattern.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/geom/polyline.hpp"

namespace plushie {

Patch::Patch() : mesh_(std::make_unique<PatchMesh>()) { mesh_->add_property(vertex3d_, "plushie:vertex3d"); }

Patch::Patch(const Patch& o)
    : id(o.id), name(o.name), part(o.part), mesh_(std::make_unique<PatchMesh>(*o.mesh_)), vertex3d_(o.vertex3d_) {}

Patch& Patch::operator=(const Patch& o) {
  if (this != &o) *this = Patch(o);
  return *this;
}

Patch Patch::from_triangles(int32_t id, std::string name, const std::vector<Eigen::Vector2d>& uv,
                            const std::vector<std::array<int32_t, 3>>& triangles,
                            const std::vector<int32_t>& vertex3d) {
  if (uv.size() != vertex3d.size()) throw std::logic_error("Patch: uv and vertex3d differ in size");
  Patch p;
  p.id = id;
  p.name = std::move(name);
  // Reserved up front: a 200k patch otherwise grows its arrays a dozen times.
  p.mesh_->reserve(uv.size(), uv.size() + triangles.size() + 1, triangles.size());
  std::vector<PatchMesh::VertexHandle> vh;
  vh.reserve(uv.size());
  for (size_t i = 0; i < uv.size(); ++i) {
    vh.push_back(p.mesh_->add_vertex(PatchMesh::Point(uv[i].x(), uv[i].y(), 0.0)));
    p.mesh_->property(p.vertex3d_, vh.back()) = vertex3d[i];
  }
  for (const auto& t : triangles) {
    auto fh = p.mesh_->add_face(vh[t[0]], vh[t[1]], vh[t[2]]);
    if (!fh.is_valid()) throw std::logic_error("Patch: triangle is not manifold");
  }
  return p;
}

Eigen::Vector2d Patch::uv(int32_t i) const {
  const auto& q = mesh_->point(PatchMesh::VertexHandle(i));
  return {q[0], q[1]};
}

void Patch::set_uv(int32_t i, const Eigen::Vector2d& p) {
  mesh_->set_point(PatchMesh::VertexHandle(i), PatchMesh::Point(p.x(), p.y(), 0.0));
}

int32_t Patch::vertex3d(int32_t i) const { return mesh_->property(vertex3d_, PatchMesh::VertexHandle(i)); }
void Patch::set_vertex3d(int32_t i, int32_t v3) { mesh_->property(vertex3d_, PatchMesh::VertexHandle(i)) = v3; }

std::vector<Eigen::Vector2d> Patch::all_uv() const {
  std::vector<Eigen::Vector2d> out(num_vertices());
  for (int32_t i = 0; i < num_vertices(); ++i) out[i] = uv(i);
  return out;
}

void Patch::set_all_uv(const std::vector<Eigen::Vector2d>& uv) {
  for (int32_t i = 0; i < num_vertices(); ++i) set_uv(i, uv[i]);
}

std::vector<std::array<int32_t, 3>> Patch::triangles() const {
  std::vector<std::array<int32_t, 3>> out;
  out.reserve(mesh_->n_faces());
  for (auto fh : mesh_->faces()) {
    std::array<int32_t, 3> t{};
    int k = 0;
    for (auto vh : mesh_->fv_range(fh)) t[k++] = vh.idx();
    out.push_back(t);
  }
  return out;
}

std::vector<std::vector<int32_t>> Patch::boundary_loops() const {
  std::vector<std::vector<int32_t>> loops;
  std::vector<uint8_t> seen(mesh_->n_halfedges(), 0);
  for (auto heh : mesh_->halfedges()) {
    if (!mesh_->is_boundary(heh) || seen[heh.idx()]) continue;
    // A boundary halfedge has no face; with CCW faces, boundary halfedges run clockwise around the
    // outer loop, so the loop is collected and then reversed.
    std::vector<int32_t> loop;
    auto h = heh;
    do {
      seen[h.idx()] = 1;
      loop.push_back(mesh_->from_vertex_handle(h).idx());
      h = mesh_->next_halfedge_handle(h);
    } while (h != heh && loop.size() <= mesh_->n_halfedges());
    std::reverse(loop.begin(), loop.end());
    loops.push_back(std::move(loop));
  }
  auto loop_area = [&](const std::vector<int32_t>& l) {
    std::vector<Eigen::Vector2d> pts;
    for (int32_t i : l) pts.push_back(uv(i));
    return signed_area(pts);
  };
  std::sort(loops.begin(), loops.end(), [&](const auto& a, const auto& b) {
    return std::abs(loop_area(a)) > std::abs(loop_area(b));
  });
  // Orient: outer CCW, holes CW (as seen from the fabric's outer side).
  for (size_t k = 0; k < loops.size(); ++k) {
    const double a = loop_area(loops[k]);
    if ((k == 0) != (a > 0)) std::reverse(loops[k].begin(), loops[k].end());
  }
  return loops;
}

std::vector<uint8_t> Patch::boundary_flags() const {
  std::vector<uint8_t> flags(num_vertices(), 0);
  for (auto vh : mesh_->vertices())
    if (mesh_->is_boundary(vh)) flags[vh.idx()] = 1;
  return flags;
}

double Patch::area() const {
  double a = 0.0;
  for (const auto& t : triangles()) a += triangle_area(uv(t[0]), uv(t[1]), uv(t[2]));
  return a;
}

std::string Patch::validity_problem(bool outline_may_touch) const {
  double total = std::max(area(), 1e-300);
  for (const auto& t : triangles()) {
    const double a = triangle_area(uv(t[0]), uv(t[1]), uv(t[2]));
    if (!std::isfinite(a)) return "a triangle has non-finite coordinates";
    if (a <= 1e-12 * total) return "a triangle is flipped or degenerate";
  }
  if (outline_may_touch) return {};
  for (const auto& loop : boundary_loops()) {
    std::vector<Eigen::Vector2d> pts;
    for (int32_t i : loop) pts.push_back(uv(i));
    if (!is_simple_polygon(pts)) return "the outline intersects itself";
  }
  return {};
}

const Patch& Pattern::patch(int32_t id) const {
  for (const auto& p : patches)
    if (p.id == id) return p;
  throw std::out_of_range("no patch with id " + std::to_string(id));
}

Patch& Pattern::patch(int32_t id) {
  return const_cast<Patch&>(static_cast<const Pattern*>(this)->patch(id));
}

int32_t Pattern::num_vertices3d() const {
  int32_t n = 0;
  for (const auto& p : patches)
    for (int32_t i = 0; i < p.num_vertices(); ++i) n = std::max(n, p.vertex3d(i) + 1);
  return n;
}

double Pattern::side_length(const SeamSide& side) const {
  const Patch& p = patch(side.patch);
  double len = 0.0;
  for (size_t i = 1; i < side.vertices.size(); ++i) len += (p.uv(side.vertices[i]) - p.uv(side.vertices[i - 1])).norm();
  return len;
}

double Pattern::max_seam_mismatch() const {
  double worst = 0.0;
  for (const auto& s : seams) {
    const double a = side_length(s.sides[0]), b = side_length(s.sides[1]);
    const double m = std::max(a, b);
    if (m > 0) worst = std::max(worst, std::abs(a - b) / m);
  }
  return worst;
}

}  // namespace plushie
