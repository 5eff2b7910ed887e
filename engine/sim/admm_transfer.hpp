#pragma once
// The cloth's stress carried across a remesh (the ADMM solver's reset after an operation meshed the
// pattern afresh): each new face takes the stress of the old face it lies on (SimMesh::face_origin).
#include <array>
#include <cstdint>
#include <vector>

#include "engine/core/huge_pages.hpp"

namespace plushie {

// For each face of a new topology, the map M with u = M F on the face of the old topology it lies on
// (9 per face, row-major; zero where it lies on none): the scaled stress as a map of 3D tangent vectors,
// so it depends on neither face's rest frame; u = M F then carries it onto the new face's F.
//   origin   #F_new: the old face each new face lies on, -1 for none
//   tri      #F_old x 3, x (#V_old x 3), u (#F_old x 6), b_old (#F_old x 6): the old faces' state and rest
//            gradients
std::vector<double> stress_maps(const std::vector<int32_t>& origin, const std::vector<std::array<int32_t, 3>>& tri,
                                const std::vector<double>& x, const HugeVector<double>& u, const HugeVector<double>& b_old);

// A new face's multipliers (6: two columns of 3) from its map M (9, row-major) and its F (columns f0, f1),
// scaled by `scale` (the old rho over the new).
inline void carry_stress(const double* M, const double f0[3], const double f1[3], double scale, double* u) {
  for (int d = 0; d < 3; ++d) {
    u[d] = scale * (M[3 * d] * f0[0] + M[3 * d + 1] * f0[1] + M[3 * d + 2] * f0[2]);
    u[3 + d] = scale * (M[3 * d] * f1[0] + M[3 * d + 1] * f1[1] + M[3 * d + 2] * f1[2]);
  }
}

}  // namespace plushie
