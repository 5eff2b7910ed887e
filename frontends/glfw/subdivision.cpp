// Reads: the SimMesh's tri, x/y/z. Writes: the refiner (on topology changes), positions_, normals_,
// triangles_. Serial, on the UI thread, in a fixed order.
#include "frontends/glfw/subdivision.hpp"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <algorithm>
#include <cmath>

namespace plushie::gui {

using namespace OpenSubdiv;

namespace {

struct Point {
  float p[3];
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0.0f; }
  void AddWithWeight(const Point& s, float w) {
    p[0] += w * s.p[0];
    p[1] += w * s.p[1];
    p[2] += w * s.p[2];
  }
};

}  // namespace

struct DisplaySurface::Impl {
  std::unique_ptr<Far::TopologyRefiner> refiner;
  std::vector<std::array<int32_t, 3>> tri;  // the topology the refiner was built from
  int built_level = -1;
  std::vector<Point> buffer;                // all levels, level 0 first
  std::vector<int> level_offset;
};

DisplaySurface::DisplaySurface() : impl_(std::make_unique<Impl>()) {}
DisplaySurface::~DisplaySurface() = default;

void DisplaySurface::update(const SimMesh& m, const Eigen::Vector3d& origin, int level, int64_t max_faces) {
  level = std::clamp(level, 0, 3);
  while (level > 0 && static_cast<int64_t>(m.num_faces()) << (2 * level) > max_faces) --level;
  topology_changed_ = impl_->tri != m.tri || impl_->built_level != level;
  if (topology_changed_) {
    impl_->tri = m.tri;
    impl_->built_level = level;
    impl_->refiner.reset();
    if (level > 0 && m.num_faces() > 0) {
      std::vector<int> verts_per_face(m.num_faces(), 3), indices;
      indices.reserve(3 * m.tri.size());
      for (const auto& t : m.tri) indices.insert(indices.end(), {t[0], t[1], t[2]});
      Far::TopologyDescriptor desc;
      desc.numVertices = m.num_vertices();
      desc.numFaces = m.num_faces();
      desc.numVertsPerFace = verts_per_face.data();
      desc.vertIndicesPerFace = indices.data();
      Sdc::Options sdc;
      sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
      using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
      impl_->refiner.reset(Factory::Create(desc, Factory::Options(Sdc::SCHEME_LOOP, sdc)));
      if (impl_->refiner) {
        Far::TopologyRefiner::UniformOptions uo(level);
        uo.fullTopologyInLastLevel = true;
        impl_->refiner->RefineUniform(uo);
      }
    }
    if (!impl_->refiner) level = 0;
    impl_->level_offset.assign(1, 0);
    int total = m.num_vertices();
    for (int l = 1; l <= level; ++l) {
      impl_->level_offset.push_back(total);
      total += impl_->refiner->GetLevel(l).GetNumVertices();
    }
    impl_->buffer.resize(total);
    // Faces of the finest level.
    triangles_.clear();
    if (level == 0) {
      for (const auto& t : m.tri) triangles_.insert(triangles_.end(), {uint32_t(t[0]), uint32_t(t[1]), uint32_t(t[2])});
    } else {
      const Far::TopologyLevel& last = impl_->refiner->GetLevel(level);
      for (int f = 0; f < last.GetNumFaces(); ++f) {
        const Far::ConstIndexArray fv = last.GetFaceVertices(f);
        triangles_.insert(triangles_.end(), {uint32_t(fv[0]), uint32_t(fv[1]), uint32_t(fv[2])});
      }
    }
  }
  level_ = impl_->built_level > 0 && impl_->refiner ? impl_->built_level : 0;
  for (int32_t v = 0; v < m.num_vertices(); ++v)
    impl_->buffer[v] = {{static_cast<float>(m.x[v] + origin.x()), static_cast<float>(m.y[v] + origin.y()),
                         static_cast<float>(m.z[v] + origin.z())}};
  if (level_ > 0) {
    Far::PrimvarRefiner primvar(*impl_->refiner);
    for (int l = 1; l <= level_; ++l) {
      Point* src = impl_->buffer.data() + impl_->level_offset[l - 1];
      Point* dst = impl_->buffer.data() + impl_->level_offset[l];
      primvar.Interpolate(l, src, dst);
    }
  }
  const int n = level_ > 0 ? impl_->refiner->GetLevel(level_).GetNumVertices() : m.num_vertices();
  const Point* p = impl_->buffer.data() + impl_->level_offset[level_];
  positions_.resize(3 * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) positions_[3 * i + d] = p[i].p[d];
  // Area-weighted vertex normals.
  normals_.assign(3 * static_cast<size_t>(n), 0.0f);
  for (size_t t = 0; t < triangles_.size(); t += 3) {
    const float* a = &positions_[3 * triangles_[t]];
    const float* b = &positions_[3 * triangles_[t + 1]];
    const float* c = &positions_[3 * triangles_[t + 2]];
    const float u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const float cr[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) normals_[3 * triangles_[t + k] + d] += cr[d];
  }
  for (int i = 0; i < n; ++i) {
    float* nn = &normals_[3 * i];
    const float len = std::sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
    if (len > 0) {
      nn[0] /= len;
      nn[1] /= len;
      nn[2] /= len;
    }
  }
}

std::vector<uint32_t> DisplaySurface::refine_chain(const std::vector<int32_t>& chain) const {
  std::vector<uint32_t> cur(chain.begin(), chain.end());
  for (int l = 0; l < level_; ++l) {
    const Far::TopologyLevel& parent = impl_->refiner->GetLevel(l);
    const uint32_t nv = static_cast<uint32_t>(parent.GetNumVertices());
    std::vector<uint32_t> next;
    for (size_t i = 0; i < cur.size(); ++i) {
      next.push_back(cur[i]);  // a vertex's child keeps its index
      if (i + 1 == cur.size()) break;
      const int e = parent.FindEdge(static_cast<int>(cur[i]), static_cast<int>(cur[i + 1]));
      if (e >= 0) next.push_back(nv + static_cast<uint32_t>(e));  // Loop: no face children before edges
    }
    cur.swap(next);
  }
  return cur;
}

}  // namespace plushie::gui
