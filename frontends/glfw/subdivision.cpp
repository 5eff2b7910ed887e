// Reads: the SimMesh's tri, x/y/z, the texture coordinates. Writes: the refiner (on topology changes) and
// the drawn arrays. Serial, in a fixed order: DisplaySurface on whichever thread owns it (SurfaceWorker's
// own thread in the window), so the result does not depend on threads.
#include "frontends/glfw/subdivision.hpp"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <algorithm>
#include <cmath>

namespace plushie::gui {

using namespace OpenSubdiv;

namespace {

template <int N>
struct Value {
  float p[N];
  void Clear(void* = nullptr) { std::fill(p, p + N, 0.0f); }
  void AddWithWeight(const Value& s, float w) {
    for (int i = 0; i < N; ++i) p[i] += w * s.p[i];
  }
};

}  // namespace

struct DisplaySurface::Impl {
  std::unique_ptr<Far::TopologyRefiner> refiner;
  std::vector<std::array<int32_t, 3>> tri;  // the topology the refiner was built from
  SurfaceUV uv;
  bool has_uv = false;
  int built_level = -1;
  std::vector<Value<3>> vbuf;  // vertex positions, all levels, level 0 first
  std::vector<int> voff;
  std::vector<Value<2>> fbuf;  // face-varying (u, v), all levels
  std::vector<int> foff;
  std::vector<uint32_t> drawn_vertex;  // per drawn vertex: its refined vertex
};

DisplaySurface::DisplaySurface() : impl_(std::make_unique<Impl>()) {}
DisplaySurface::~DisplaySurface() = default;

void DisplaySurface::update(const SimMesh& m, const Eigen::Vector3d& origin, int level, const SurfaceUV* uv,
                            int64_t max_faces) {
  Impl& im = *impl_;
  level = std::clamp(level, 0, 3);
  while (level > 0 && static_cast<int64_t>(m.num_faces()) << (2 * level) > max_faces) --level;
  const bool want_uv = uv && uv->corners.size() == 3 * m.tri.size() && !uv->values.empty();
  const bool rebuild = im.tri != m.tri || im.built_level != level || im.has_uv != want_uv || (want_uv && !(im.uv == *uv));
  if (rebuild) {
    im.tri = m.tri;
    im.built_level = level;
    im.has_uv = want_uv;
    im.uv = want_uv ? *uv : SurfaceUV{};
    im.refiner.reset();
    if (level > 0 && m.num_faces() > 0) {
      std::vector<int> verts_per_face(m.num_faces(), 3), indices;
      indices.reserve(3 * m.tri.size());
      for (const auto& t : m.tri) indices.insert(indices.end(), {t[0], t[1], t[2]});
      Far::TopologyDescriptor desc;
      desc.numVertices = m.num_vertices();
      desc.numFaces = m.num_faces();
      desc.numVertsPerFace = verts_per_face.data();
      desc.vertIndicesPerFace = indices.data();
      Far::TopologyDescriptor::FVarChannel channel;
      if (want_uv) {
        channel.numValues = static_cast<int>(im.uv.values.size() / 2);
        channel.valueIndices = im.uv.corners.data();
        desc.numFVarChannels = 1;
        desc.fvarChannels = &channel;
      }
      Sdc::Options sdc;
      sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
      sdc.SetFVarLinearInterpolation(Sdc::Options::FVAR_LINEAR_ALL);  // the pattern is flat: (u, v) is linear
      using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
      im.refiner.reset(Factory::Create(desc, Factory::Options(Sdc::SCHEME_LOOP, sdc)));
      if (im.refiner) {
        Far::TopologyRefiner::UniformOptions uo(level);
        uo.fullTopologyInLastLevel = true;
        im.refiner->RefineUniform(uo);
      }
    }
    if (!im.refiner) im.built_level = 0;
    const int L = im.built_level;
    im.voff.assign(1, 0);
    im.foff.assign(1, 0);
    int vtotal = m.num_vertices(), ftotal = want_uv ? static_cast<int>(im.uv.values.size() / 2) : 0;
    for (int l = 1; l <= L; ++l) {
      im.voff.push_back(vtotal);
      vtotal += im.refiner->GetLevel(l).GetNumVertices();
      im.foff.push_back(ftotal);
      if (want_uv) ftotal += im.refiner->GetLevel(l).GetNumFVarValues(0);
    }
    im.vbuf.resize(vtotal);
    im.fbuf.resize(ftotal);
    for (int i = 0; want_uv && i < static_cast<int>(im.uv.values.size() / 2); ++i)
      im.fbuf[i] = {{im.uv.values[2 * i], im.uv.values[2 * i + 1]}};
    // The drawn triangles, and which refined vertex each drawn vertex shows.
    triangles_.clear();
    im.drawn_vertex.clear();
    const int nverts = L > 0 ? im.refiner->GetLevel(L).GetNumVertices() : m.num_vertices();
    if (!want_uv) {
      im.drawn_vertex.resize(nverts);
      for (int i = 0; i < nverts; ++i) im.drawn_vertex[i] = static_cast<uint32_t>(i);
    }
    auto add_face = [&](const int* fv, const int* fval) {
      for (int k = 0; k < 3; ++k) {
        const uint32_t d = static_cast<uint32_t>(want_uv ? fval[k] : fv[k]);
        if (want_uv) {
          if (im.drawn_vertex.size() <= d) im.drawn_vertex.resize(d + 1, 0);
          im.drawn_vertex[d] = static_cast<uint32_t>(fv[k]);
        }
        triangles_.push_back(d);
      }
    };
    if (L == 0) {
      for (size_t f = 0; f < m.tri.size(); ++f) add_face(m.tri[f].data(), want_uv ? &im.uv.corners[3 * f] : nullptr);
    } else {
      const Far::TopologyLevel& last = im.refiner->GetLevel(L);
      for (int f = 0; f < last.GetNumFaces(); ++f) {
        const Far::ConstIndexArray fv = last.GetFaceVertices(f);
        const int v3[3] = {fv[0], fv[1], fv[2]};
        if (want_uv) {
          const Far::ConstIndexArray fval = last.GetFaceFVarValues(f, 0);
          const int u3[3] = {fval[0], fval[1], fval[2]};
          add_face(v3, u3);
        } else {
          add_face(v3, nullptr);
        }
      }
    }
  }
  const int L = im.built_level;
  level_ = L;
  for (int32_t v = 0; v < m.num_vertices(); ++v)
    im.vbuf[v] = {{static_cast<float>(m.x[v] + origin.x()), static_cast<float>(m.y[v] + origin.y()),
                   static_cast<float>(m.z[v] + origin.z())}};
  if (L > 0) {
    Far::PrimvarRefiner primvar(*im.refiner);
    for (int l = 1; l <= L; ++l) {
      Value<3>* src = im.vbuf.data() + im.voff[l - 1];
      Value<3>* dst = im.vbuf.data() + im.voff[l];
      primvar.Interpolate(l, src, dst);
      if (rebuild && im.has_uv) {
        Value<2>* fsrc = im.fbuf.data() + im.foff[l - 1];
        Value<2>* fdst = im.fbuf.data() + im.foff[l];
        primvar.InterpolateFaceVarying(l, fsrc, fdst, 0);
      }
    }
  }
  const int n = L > 0 ? im.refiner->GetLevel(L).GetNumVertices() : m.num_vertices();
  const Value<3>* p = im.vbuf.data() + im.voff[L];
  vertex_positions_.resize(3 * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) vertex_positions_[3 * i + d] = p[i].p[d];
  // Area-weighted normals per refined vertex (shared across seams: the surface is smooth there).
  std::vector<float> vn(3 * static_cast<size_t>(n), 0.0f);
  for (size_t t = 0; t < triangles_.size(); t += 3) {
    const uint32_t a = im.drawn_vertex[triangles_[t]], b = im.drawn_vertex[triangles_[t + 1]],
                   c = im.drawn_vertex[triangles_[t + 2]];
    const float* pa = &vertex_positions_[3 * a];
    const float* pb = &vertex_positions_[3 * b];
    const float* pc = &vertex_positions_[3 * c];
    const float u[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]}, w[3] = {pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]};
    const float cr[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    for (uint32_t v : {a, b, c})
      for (int d = 0; d < 3; ++d) vn[3 * v + d] += cr[d];
  }
  for (int i = 0; i < n; ++i) {
    float* nn = &vn[3 * i];
    const float len = std::sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
    if (len > 0) nn[0] /= len, nn[1] /= len, nn[2] /= len;
  }
  const size_t drawn = im.drawn_vertex.size();
  positions_.resize(3 * drawn);
  normals_.resize(3 * drawn);
  for (size_t i = 0; i < drawn; ++i)
    for (int d = 0; d < 3; ++d) {
      positions_[3 * i + d] = vertex_positions_[3 * im.drawn_vertex[i] + d];
      normals_[3 * i + d] = vn[3 * im.drawn_vertex[i] + d];
    }
  if (rebuild) {
    uvs_.clear();
    if (im.has_uv) {
      const Value<2>* q = im.fbuf.data() + im.foff[L];
      uvs_.resize(2 * drawn);
      for (size_t i = 0; i < drawn; ++i) uvs_[2 * i] = q[i].p[0], uvs_[2 * i + 1] = q[i].p[1];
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

SurfaceWorker::SurfaceWorker() { thread_ = std::thread([this] { run(); }); }

SurfaceWorker::~SurfaceWorker() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

uint64_t SurfaceWorker::request(SurfaceRequest r) {
  std::lock_guard lock(mu_);
  pending_ = std::move(r);
  pending_serial_ = ++next_serial_;
  cv_.notify_all();
  return pending_serial_;
}

std::shared_ptr<const SurfaceArrays> SurfaceWorker::latest() const {
  std::lock_guard lock(mu_);
  return latest_;
}

void SurfaceWorker::wait(uint64_t serial) const {
  std::unique_lock lock(mu_);
  cv_.wait(lock, [&] { return stop_ || (latest_ && latest_->serial >= serial); });
}

void SurfaceWorker::run() {
  for (;;) {
    SurfaceRequest r;
    uint64_t serial = 0;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [&] { return stop_ || pending_.has_value(); });
      if (stop_) return;
      r = std::move(*pending_);
      pending_.reset();
      serial = pending_serial_;
    }
    surface_.update(*r.mesh, r.origin, r.level, r.uv.get());
    auto out = std::make_shared<SurfaceArrays>();
    out->serial = serial;
    out->doc_revision = r.doc_revision;
    out->level = surface_.level();
    out->positions = surface_.positions();
    out->normals = surface_.normals();
    out->uvs = surface_.uvs();
    out->triangles = surface_.triangles();
    out->face_rgb = std::move(r.face_rgb);
    const auto& pos = surface_.vertex_positions();
    for (const auto& chain : r.seams) {
      const auto fine = surface_.refine_chain(chain);
      for (size_t i = 0; i + 1 < fine.size(); ++i)
        for (uint32_t v : {fine[i], fine[i + 1]}) out->seam_xyz.insert(out->seam_xyz.end(), {pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]});
    }
    std::lock_guard lock(mu_);
    latest_ = std::move(out);
    cv_.notify_all();
  }
}

}  // namespace plushie::gui
