// Tension-field energy kernel: energy and gradient of the per-triangle stretch limit minus pressure
// times volume (tension_field.hpp).
//
// Reads:  tri, rest (through TriangleRest), vf_offset/vf_face, pinned, x
// Writes: face_grad (per face, its own 9 slots), then grad (per vertex, its own 3 slots)
//
// Two parallel passes: each face computes its energy and its three corner gradients from positions that
// nobody writes; each vertex then gathers its faces' corner gradients in ascending CSR order. The energy
// is summed by par::deterministic_reduce (tbb::parallel_deterministic_reduce) over a fixed split, so energy and
// gradient are bit-identical for any thread count. TriangleRest::build (reads tri, rest, vf_offset/vf_face;
// writes per face its own inverse rest frame and area, then per vertex its own area) is parallel the same
// way: each face from its own edges, each vertex from its faces in CSR order.
#include "engine/sim/tension_field.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include "engine/core/parallel.hpp"
#include "engine/sim/workspace.hpp"

namespace plushie {

namespace {

struct Stretches {
  double s[2];
  double u[2][3];  // left singular vectors (3D)
  double v[2][2];  // right singular vectors (2D)
};

// Singular values and vectors of the 3x2 deformation gradient F (columns f0, f1).
inline void principal_stretches(const double f0[3], const double f1[3], Stretches& out) {
  const double a = f0[0] * f0[0] + f0[1] * f0[1] + f0[2] * f0[2];
  const double b = f0[0] * f1[0] + f0[1] * f1[1] + f0[2] * f1[2];
  const double c = f1[0] * f1[0] + f1[1] * f1[1] + f1[2] * f1[2];
  const double mean = 0.5 * (a + c), dev = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  const double l1 = mean + dev, l2 = std::max(0.0, mean - dev);
  double v0x, v0y;
  if (dev > 1e-14 * (a + c)) {
    // (l1 - c, b) and (b, l1 - a) are both eigenvectors; take the better conditioned one.
    if (std::abs(l1 - c) >= std::abs(l1 - a)) { v0x = l1 - c; v0y = b; }
    else { v0x = b; v0y = l1 - a; }
    const double n = std::hypot(v0x, v0y);
    v0x /= n;
    v0y /= n;
  } else {
    v0x = 1.0;
    v0y = 0.0;
  }
  out.v[0][0] = v0x; out.v[0][1] = v0y;
  out.v[1][0] = -v0y; out.v[1][1] = v0x;
  out.s[0] = std::sqrt(l1);
  out.s[1] = std::sqrt(l2);
  for (int i = 0; i < 2; ++i) {
    const double inv = out.s[i] > 1e-300 ? 1.0 / out.s[i] : 0.0;
    for (int d = 0; d < 3; ++d) out.u[i][d] = (f0[d] * out.v[i][0] + f1[d] * out.v[i][1]) * inv;
  }
}

}  // namespace

void TriangleRest::build(const SimMesh& m) {
  const int32_t nf = m.num_faces();
  inv00.resize(nf); inv01.resize(nf); inv10.resize(nf); inv11.resize(nf); area.resize(nf);
  std::atomic<bool> missing{false};
  par::parallel_for(0, nf, kFaceGrain, [&](const par::Range& r) {
    for (int32_t f = r.begin(); f != r.end(); ++f) {
      const auto& t = m.tri[f];
      const int32_t e01 = m.find_edge(t[0], t[1]), e02 = m.find_edge(t[0], t[2]), e12 = m.find_edge(t[1], t[2]);
      if (e01 < 0 || e02 < 0 || e12 < 0) {
        missing.store(true, std::memory_order_relaxed);
        continue;
      }
      const double l01 = m.rest[e01], l02 = m.rest[e02], l12 = m.rest[e12];
      // Lay the rest triangle in 2D: p0 = 0, p1 = (l01, 0), p2 from the law of cosines.
      const double px = (l01 * l01 + l02 * l02 - l12 * l12) / (2.0 * l01);
      const double py = std::sqrt(std::max(l02 * l02 - px * px, 1e-18 * l02 * l02));
      // Dm = [[l01, px], [0, py]]
      const double det = l01 * py;
      inv00[f] = py / det;
      inv01[f] = -px / det;
      inv10[f] = 0.0;
      inv11[f] = l01 / det;
      area[f] = 0.5 * det;
    }
  });
  if (missing) throw std::logic_error("TriangleRest: triangle edge missing");
  vertex_area.resize(m.num_vertices());
  par::parallel_for(0, m.num_vertices(), kVertexGrain, [&](const par::Range& r) {
    for (int32_t v = r.begin(); v != r.end(); ++v) {
      double a = 0.0;
      for (int32_t k = m.vf_offset[v]; k < m.vf_offset[v + 1]; ++k) a += area[m.vf_face[k]] / 3.0;
      vertex_area[v] = a;
    }
  });
}

double tension_field_energy(const SimMesh& m, const TriangleRest& rest, const TensionFieldParams& prm,
                            const std::vector<double>& x, std::vector<double>& grad, std::vector<double>& face_grad) {
  const int32_t nf = m.num_faces(), nv = m.num_vertices();
  face_grad.resize(static_cast<size_t>(nf) * 9);
  grad.resize(static_cast<size_t>(nv) * 3);
  const double k = prm.stiffness, smax = prm.stretch_max, p = prm.pressure;

  const double energy = par::deterministic_reduce(
      0, nf, kFaceGrain, 0.0,
      [&](const par::Range& r, double acc) {
        for (int32_t f = r.begin(); f != r.end(); ++f) {
          const auto& t = m.tri[f];
          const double* x0 = &x[3 * t[0]];
          const double* x1 = &x[3 * t[1]];
          const double* x2 = &x[3 * t[2]];
          const double e1[3] = {x1[0] - x0[0], x1[1] - x0[1], x1[2] - x0[2]};
          const double e2[3] = {x2[0] - x0[0], x2[1] - x0[1], x2[2] - x0[2]};
          // F = [e1 e2] Dm^-1
          const double a00 = rest.inv00[f], a01 = rest.inv01[f], a10 = rest.inv10[f], a11 = rest.inv11[f];
          double f0[3], f1[3];
          for (int d = 0; d < 3; ++d) {
            f0[d] = e1[d] * a00 + e2[d] * a10;
            f1[d] = e1[d] * a01 + e2[d] * a11;
          }
          Stretches s;
          principal_stretches(f0, f1, s);
          double P0[3] = {0, 0, 0}, P1[3] = {0, 0, 0};  // columns of dPsi/dF
          double psi = 0.0;
          for (int i = 0; i < 2; ++i) {
            const double over = s.s[i] - smax;
            if (over <= 0) continue;
            psi += 0.5 * k * over * over;
            for (int d = 0; d < 3; ++d) {
              P0[d] += k * over * s.u[i][d] * s.v[i][0];
              P1[d] += k * over * s.u[i][d] * s.v[i][1];
            }
          }
          const double A = rest.area[f];
          // dE/d[e1 e2] = A P Dm^-T
          double g1[3], g2[3];
          for (int d = 0; d < 3; ++d) {
            g1[d] = A * (P0[d] * a00 + P1[d] * a01);
            g2[d] = A * (P0[d] * a10 + P1[d] * a11);
          }
          // Volume: V = sum x0 . (x1 x x2) / 6; dV/dx0 = x1 x x2 / 6, and cyclically.
          const double c0[3] = {x1[1] * x2[2] - x1[2] * x2[1], x1[2] * x2[0] - x1[0] * x2[2], x1[0] * x2[1] - x1[1] * x2[0]};
          const double c1[3] = {x2[1] * x0[2] - x2[2] * x0[1], x2[2] * x0[0] - x2[0] * x0[2], x2[0] * x0[1] - x2[1] * x0[0]};
          const double c2[3] = {x0[1] * x1[2] - x0[2] * x1[1], x0[2] * x1[0] - x0[0] * x1[2], x0[0] * x1[1] - x0[1] * x1[0]};
          const double vol = (x0[0] * c0[0] + x0[1] * c0[1] + x0[2] * c0[2]) / 6.0;
          double* out = &face_grad[static_cast<size_t>(f) * 9];
          for (int d = 0; d < 3; ++d) {
            out[d] = -(g1[d] + g2[d]) - p * c0[d] / 6.0;
            out[3 + d] = g1[d] - p * c1[d] / 6.0;
            out[6 + d] = g2[d] - p * c2[d] / 6.0;
          }
          acc += A * psi - p * vol;
        }
        return acc;
      },
      [](double a, double b) { return a + b; });

  par::parallel_for(0, nv, kVertexGrain, [&](const auto& r) {
    for (int32_t v = r.begin(); v != r.end(); ++v) {
      double g[3] = {0, 0, 0};
      if (!m.pinned[v]) {
        for (int32_t j = m.vf_offset[v]; j < m.vf_offset[v + 1]; ++j) {
          const int32_t f = m.vf_face[j];
          const int corner = m.tri[f][0] == v ? 0 : (m.tri[f][1] == v ? 1 : 2);
          const double* fg = &face_grad[static_cast<size_t>(f) * 9 + 3 * corner];
          g[0] += fg[0];
          g[1] += fg[1];
          g[2] += fg[2];
        }
      }
      grad[3 * v] = g[0];
      grad[3 * v + 1] = g[1];
      grad[3 * v + 2] = g[2];
    }
  });
  return energy;
}

double max_principal_stretch(const SimMesh& m, const TriangleRest& rest, const std::vector<double>& x) {
  double worst = 0.0;
  for (int32_t f = 0; f < m.num_faces(); ++f) {
    const auto& t = m.tri[f];
    double f0[3], f1[3];
    for (int d = 0; d < 3; ++d) {
      const double e1 = x[3 * t[1] + d] - x[3 * t[0] + d], e2 = x[3 * t[2] + d] - x[3 * t[0] + d];
      f0[d] = e1 * rest.inv00[f] + e2 * rest.inv10[f];
      f1[d] = e1 * rest.inv01[f] + e2 * rest.inv11[f];
    }
    Stretches s;
    principal_stretches(f0, f1, s);
    worst = std::max(worst, s.s[0]);
  }
  return worst;
}

}  // namespace plushie
