// The stress carried across a remesh (admm_transfer.hpp).
//
// Reads:  the old faces' tri, x, u and rest gradients b_old, and each new face's origin; writes per new
//         face its own 9 values of the maps.
// Why the result does not depend on the thread count: each new face reads only the old state and writes
//         only its own slots.
#include "engine/sim/admm_transfer.hpp"

#include <Eigen/Core>

#include "engine/core/parallel.hpp"
#include "engine/sim/workspace.hpp"

namespace plushie {

std::vector<double> stress_maps(const std::vector<int32_t>& origin, const std::vector<std::array<int32_t, 3>>& tri,
                                const std::vector<double>& x, const HugeVector<double>& u, const HugeVector<double>& b_old) {
  const int32_t nf_old = static_cast<int32_t>(tri.size());
  std::vector<double> maps(9 * origin.size(), 0.0);
  par::parallel_for(0, static_cast<int32_t>(origin.size()), kFaceGrain, [&](const par::Range& r) {
    for (int32_t f = r.begin(); f != r.end(); ++f) {
      const int32_t g = origin[f];
      if (g < 0 || g >= nf_old) continue;
      const auto& t = tri[g];
      const double* bg = &b_old[6 * static_cast<size_t>(g)];
      Eigen::Matrix<double, 3, 2> F, U;
      for (int d = 0; d < 3; ++d) {
        F(d, 0) = bg[0] * x[3 * t[0] + d] + bg[2] * x[3 * t[1] + d] + bg[4] * x[3 * t[2] + d];
        F(d, 1) = bg[1] * x[3 * t[0] + d] + bg[3] * x[3 * t[1] + d] + bg[5] * x[3 * t[2] + d];
        U(d, 0) = u[6 * static_cast<size_t>(g) + d];
        U(d, 1) = u[6 * static_cast<size_t>(g) + 3 + d];
      }
      const Eigen::Matrix2d G = F.transpose() * F;
      const double det = G(0, 0) * G(1, 1) - G(0, 1) * G(1, 0);
      if (!(det > 1e-12 * G.trace() * G.trace())) continue;  // a collapsed face carries nothing
      Eigen::Matrix2d Ginv;
      Ginv << G(1, 1) / det, -G(0, 1) / det, -G(1, 0) / det, G(0, 0) / det;
      const Eigen::Matrix3d M = U * Ginv * F.transpose();
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> out(&maps[9 * static_cast<size_t>(f)]);
      out = M;
    }
  });
  return maps;
}

}  // namespace plushie
