// The ADMM face pass's lane-generic code, included by stretch_projection.hpp for the baseline instruction
// set and again by admm_faces_w4.cpp (AVX2) and admm_faces_w8.cpp (AVX-512), each in its own
// compilation unit and anonymous namespace (so that the compilations never merge), after a `Lanes<V>`
// for each vector type V.
//
// Reads:  FaceData's tri, x, area, b (and z, u); writes per face its own slots of z, u, rhs_out and
//         force_out. Why the result does not depend on the thread count nor on the vector width: every face
//         writes only its own slots, and every operation acts lane by lane as on a double (no fused
//         multiply-add: the face pass's units are compiled with -ffp-contract=off), so a face gets the
//         same bits alone or in two, four or eight lanes; the sums add the lanes in face order.

// clamp_stretch() for one face (V = double) or two (V = Vec2), without branches: every case is computed
// and the right one selected (a discarded lane may divide by zero), so its result for a face is
// clamp_stretch()'s to the bit, except that a non-finite w may give another non-finite z.
template <class V>
__attribute__((always_inline)) inline void clamp_stretch_lanes(const V w0[3], const V w1[3], double smax, V z0[3], V z1[3]) {
  using L = Lanes<V>;
  const V a = w0[0] * w0[0] + w0[1] * w0[1] + w0[2] * w0[2];
  const V b = w0[0] * w1[0] + w0[1] * w1[1] + w0[2] * w1[2];
  const V c = w1[0] * w1[0] + w1[1] * w1[1] + w1[2] * w1[2];
  const V mean = 0.5 * (a + c), dev2 = 0.25 * (a - c) * (a - c) + b * b;
  const double s2max = smax * smax;
  const V room = s2max - mean;
  const V dev = L::sqrt(dev2);
  const V l1 = mean + dev, l2 = L::max0(mean - dev);
  const V s1 = L::sqrt(l1), s2 = L::sqrt(l2);
  const V inv = 1.0 / (s1 * s2 * (s1 + s2));
  const auto both = l2 > s2max;
  const V k2 = L::select(both, smax * s1 * (s1 + s2) * inv, L::splat(1.0));
  const V q = L::select(both, -smax * inv, (s2max - l1) / ((smax + s1) * s1 * (l1 - l2)));
  const V p00 = k2 + q * (a - l2), p01 = q * b, p11 = k2 + q * (c - l2);
  const auto keep = ((room >= 0.0) & (dev2 <= room * room)) | (l1 <= s2max);
  for (int d = 0; d < 3; ++d) {
    const V x0 = w0[d], x1 = w1[d];
    z0[d] = L::select(keep, x0, p00 * x0 + p01 * x1);
    z1[d] = L::select(keep, x1, p01 * x0 + p11 * x1);
  }
}

// Faces f .. f + L::n - 1 of a face pass: optionally the z- and u-updates, then each corner's share of
// the next x-update's right-hand side (pressure + rho A D^T (z - u)), or with residual_form of its
// residual at x (less rho A D^T F(x)), and on checks of the force imbalance (pressure - rho A D^T u).
template <class V>
__attribute__((always_inline)) inline void face_kernel(const FaceData& fd, int32_t f, bool update_multipliers,
                                                       bool with_force, FaceSums& acc) {
  using L = Lanes<V>;
  constexpr int n = L::n;
  V X[3][3];
  for (int k = 0; k < 3; ++k)
    for (int d = 0; d < 3; ++d) {
      const double* p[n];
      for (int l = 0; l < n; ++l) p[l] = &fd.x[3 * static_cast<size_t>(fd.tri[f + l][k]) + d];
      X[k][d] = L::gather(p);
    }
  const V A = L::load(&fd.area[f], 1);
  double* zf = &fd.z[6 * static_cast<size_t>(f)];
  double* uf = &fd.u[6 * static_cast<size_t>(f)];
  const double* bf = &fd.b[6 * static_cast<size_t>(f)];
  V Z[6], U[6], B[6];
  for (int i = 0; i < 6; ++i) {
    Z[i] = L::load(zf + i, 6);
    U[i] = L::load(uf + i, 6);
    B[i] = L::load(bf + i, 6);
  }
  V f0[3], f1[3];
  for (int d = 0; d < 3; ++d) {
    f0[d] = B[0] * X[0][d] + B[2] * X[1][d] + B[4] * X[2][d];
    f1[d] = B[1] * X[0][d] + B[3] * X[1][d] + B[5] * X[2][d];
  }
  if (update_multipliers) {
    V w0[3], w1[3], z0[3], z1[3];
    // Over-relaxed: the projection sees alpha F(x) + (1 - alpha) z_old instead of F(x).
    for (int d = 0; d < 3; ++d) {
      w0[d] = fd.alpha * f0[d] + (1.0 - fd.alpha) * Z[d] + U[d];
      w1[d] = fd.alpha * f1[d] + (1.0 - fd.alpha) * Z[3 + d] + U[3 + d];
    }
    clamp_stretch_lanes(w0, w1, fd.smax, z0, z1);
    V p2 = L::splat(0.0);
    for (int d = 0; d < 3; ++d) {
      U[d] = w0[d] - z0[d];
      U[3 + d] = w1[d] - z1[d];
      Z[d] = z0[d];
      Z[3 + d] = z1[d];
      p2 += (f0[d] - z0[d]) * (f0[d] - z0[d]) + (f1[d] - z1[d]) * (f1[d] - z1[d]);
    }
    for (int i = 0; i < 6; ++i) {
      L::store(zf + i, 6, Z[i]);
      L::store(uf + i, 6, U[i]);
    }
    const V Ap2 = A * p2;
    for (int l = 0; l < n; ++l) acc.primal += L::get(Ap2, l);
  }
  for (int l = 0; l < n; ++l) acc.area += L::get(A, l);
  const V c[3][3] = {
      {X[1][1] * X[2][2] - X[1][2] * X[2][1], X[1][2] * X[2][0] - X[1][0] * X[2][2], X[1][0] * X[2][1] - X[1][1] * X[2][0]},
      {X[2][1] * X[0][2] - X[2][2] * X[0][1], X[2][2] * X[0][0] - X[2][0] * X[0][2], X[2][0] * X[0][1] - X[2][1] * X[0][0]},
      {X[0][1] * X[1][2] - X[0][2] * X[1][1], X[0][2] * X[1][0] - X[0][0] * X[1][2], X[0][0] * X[1][1] - X[0][1] * X[1][0]}};
  double* of = &fd.rhs_out[9 * static_cast<size_t>(f)];
  double* ff = &fd.force_out[9 * static_cast<size_t>(f)];
  const V rA = fd.rho * A;
  const double p6 = fd.pressure / 6.0;
  if (fd.residual_form) {
    // The right-hand side's share less the face's share of K x (rho A D^T F(x)): the x-update solves for
    // the correction of x, and the product K x costs nothing here.
    V e0[3], e1[3];
    for (int d = 0; d < 3; ++d) {
      e0[d] = Z[d] - U[d] - f0[d];
      e1[d] = Z[3 + d] - U[3 + d] - f1[d];
    }
    for (int k = 0; k < 3; ++k) {
      const V bj0 = B[2 * k], bj1 = B[2 * k + 1];
      for (int d = 0; d < 3; ++d) {
        const V pv = p6 * c[k][d];
        L::store(of + 3 * k + d, 9, pv + rA * (bj0 * e0[d] + bj1 * e1[d]));
        if (with_force) L::store(ff + 3 * k + d, 9, pv - rA * (bj0 * U[d] + bj1 * U[3 + d]));
      }
    }
  } else {
    for (int k = 0; k < 3; ++k) {
      const V bj0 = B[2 * k], bj1 = B[2 * k + 1];
      for (int d = 0; d < 3; ++d) {
        const V pv = p6 * c[k][d];
        const V du = bj0 * U[d] + bj1 * U[3 + d];
        const V dz = bj0 * Z[d] + bj1 * Z[3 + d];
        L::store(of + 3 * k + d, 9, pv + rA * (dz - du));
        if (with_force) L::store(ff + 3 * k + d, 9, pv - rA * du);
      }
    }
  }
}

// Faces [begin, end) of a face pass, Lanes<V>::n at a time and the rest one by one.
template <class V>
inline void face_range(const FaceData& fd, int32_t begin, int32_t end, bool update_multipliers, bool with_force,
                       FaceSums& acc) {
  constexpr int n = Lanes<V>::n;
  // The corners' positions are scattered over x: ask for a later group's corners now, so that their cache
  // misses overlap this group's arithmetic.
  constexpr int32_t ahead = 16;
  int32_t f = begin;
  for (; f + n <= end; f += n) {
    if (f + ahead + n <= end)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < 3; ++k) __builtin_prefetch(&fd.x[3 * static_cast<size_t>(fd.tri[f + ahead + j][k])]);
    (face_kernel<V>)(fd, f, update_multipliers, with_force, acc);  // parenthesized: no lookup in FaceData's namespace
  }
  for (; f < end; ++f) (face_kernel<double>)(fd, f, update_multipliers, with_force, acc);
}
