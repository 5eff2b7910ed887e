#pragma once
// The projection of a triangle's deformation gradient onto the allowed set {singular values <= smax}
// (the stretch limit of the ADMM solver's z-update: its face pass, engine/sim/admm_face_pass.cpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace plushie {

// Projects the 3x2 matrix w (columns w0, w1) onto {singular values <= smax}: z = w P with P the 2x2
// map that scales w's right singular vectors by k_i = min(1, smax / s_i). P is written with the Gram
// matrix G = w^T w itself (v1 v1^T = (G - l2 I) / (l1 - l2)), so no eigenvector is normalized: per taut
// face two or three square roots and one division instead of four and three, and fewer unpredictable
// branches than an eigen-decomposition (docs/performance.md, the face pass).
inline void clamp_stretch(const double w0[3], const double w1[3], double smax, double z0[3], double z1[3]) {
  const double a = w0[0] * w0[0] + w0[1] * w0[1] + w0[2] * w0[2];
  const double b = w0[0] * w1[0] + w0[1] * w1[1] + w0[2] * w1[2];
  const double c = w1[0] * w1[0] + w1[1] * w1[1] + w1[2] * w1[2];
  const double mean = 0.5 * (a + c), dev2 = 0.25 * (a - c) * (a - c) + b * b;
  const double s2max = smax * smax, room = s2max - mean;
  // l1 = mean + sqrt(dev2) <= smax^2, decided without the root (most wrinkled or slack faces).
  if (room >= 0.0 && dev2 <= room * room) {
    for (int d = 0; d < 3; ++d) { z0[d] = w0[d]; z1[d] = w1[d]; }
    return;
  }
  const double dev = std::sqrt(dev2);
  const double l1 = mean + dev, l2 = std::max(0.0, mean - dev);
  if (!(l1 > s2max)) {  // at the limit within rounding
    for (int d = 0; d < 3; ++d) { z0[d] = w0[d]; z1[d] = w1[d]; }
    return;
  }
  const double s1 = std::sqrt(l1);
  // P = k2 I + q (G - l2 I), q = (k1 - k2) / (l1 - l2), in forms that stay bounded as l1 -> l2.
  double k2, q;
  if (l2 > s2max) {
    const double s2 = std::sqrt(l2);
    const double inv = 1.0 / (s1 * s2 * (s1 + s2));
    k2 = smax * s1 * (s1 + s2) * inv;
    q = -smax * inv;
  } else {
    // |s2max - l1| <= l1 - l2 here, so q stays within 1 / ((smax + s1) s1) even for a tiny l1 - l2.
    k2 = 1.0;
    q = (s2max - l1) / ((smax + s1) * s1 * (l1 - l2));
  }
  const double p00 = k2 + q * (a - l2), p01 = q * b, p11 = k2 + q * (c - l2);
  for (int d = 0; d < 3; ++d) {
    const double x0 = w0[d], x1 = w1[d];
    z0[d] = p00 * x0 + p01 * x1;
    z1[d] = p01 * x0 + p11 * x1;
  }
}

// What the ADMM face pass reads and writes, per face (admm_face_pass.cpp): the triangles, the positions x
// (3 per vertex), the rest areas, the rest gradients b (6 per face), the state z and u (6 each), and the
// corners' shares of the next right-hand side and of the force imbalance (9 each).
struct FaceData {
  const std::array<int32_t, 3>* tri;
  const double* x;
  const double* area;
  const double* b;
  double* z;
  double* u;
  double* rhs_out;
  double* force_out;
  double alpha, smax, rho, pressure;
  bool residual_form;
};

struct FaceSums {
  double primal = 0.0;  // sum A |F - z|^2
  double area = 0.0;
};

// Two faces at once: GCC's vector of two doubles, and the same operations for one face as a double.
// Every operation acts lane by lane as on a double (no fused multiply-add, no reassociation), so a face
// gets the same bits in either lane as on its own.
using Vec2 = double __attribute__((vector_size(16)));

template <class V>
struct Lanes;

#include "engine/sim/admm_lanes_scalar.inl"

template <>
struct Lanes<Vec2> {
  using Mask = decltype(Vec2{} > Vec2{});
  static constexpr int n = 2;
  static Vec2 splat(double v) { return Vec2{v, v}; }
  // p: face f's value; stride: to the same value of face f + 1.
  static Vec2 load(const double* p, std::size_t stride) { return Vec2{p[0], p[stride]}; }
  static Vec2 gather(const double* const p[2]) { return Vec2{*p[0], *p[1]}; }
  static void store(double* p, std::size_t stride, Vec2 v) {
    p[0] = v[0];
    p[stride] = v[1];
  }
  static double get(Vec2 v, int i) { return v[i]; }
#if defined(__SSE2__)
  static Vec2 sqrt(Vec2 v) { return _mm_sqrt_pd(v); }
  // max(v, 0) as std::max(0.0, v) gives it, NaN and -0 included (maxpd returns its second operand then).
  static Vec2 max0(Vec2 v) { return _mm_max_pd(v, Vec2{0.0, 0.0}); }
#else
  static Vec2 sqrt(Vec2 v) { return Vec2{std::sqrt(v[0]), std::sqrt(v[1])}; }
  static Vec2 max0(Vec2 v) { return Vec2{std::max(0.0, v[0]), std::max(0.0, v[1])}; }
#endif
  static Vec2 select(Mask m, Vec2 a, Vec2 b) { return reinterpret_cast<Vec2>((reinterpret_cast<Mask>(a) & m) | (reinterpret_cast<Mask>(b) & ~m)); }
};

// clamp_stretch_lanes() and face_range(): the face pass's lane-generic code (admm_faces.inl), here for
// the baseline instruction set; admm_faces_w4.cpp and admm_faces_w8.cpp include it again for AVX2 and
// AVX-512, each in a compilation unit of its own.
#include "engine/sim/admm_faces.inl"

}  // namespace plushie
