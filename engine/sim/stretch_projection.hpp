#pragma once
// The projection of a triangle's deformation gradient onto the allowed set {singular values <= smax}
// (the stretch limit of the ADMM solver's z-update, engine/sim/admm_solver.cpp).
#include <algorithm>
#include <cmath>

namespace plushie {

// Projects the 3x2 matrix w (columns w0, w1) onto {singular values <= smax}: z = w P with P the 2x2
// map that scales w's right singular vectors by k_i = min(1, smax / s_i). P is written with the Gram
// matrix G = w^T w itself (v1 v1^T = (G - l2 I) / (l1 - l2)), so no eigenvector is normalized: per taut
// face two or three square roots and one division instead of four and three, and fewer unpredictable
// branches: the 200k pillow's face pass 12.1-12.3 ms instead of 14.3-14.5 (plushie_bench --iteration).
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

}  // namespace plushie
