#pragma once
// The stuffed shape as an optimisation (docs/solver.md): the cloth may compress and wrinkle freely but
// no triangle may stretch beyond its limit in any direction; pressure pushes the volume up. Minimised:
//
//   E(x) = sum_t A_t (k/2) sum_i max(0, s_i(t) - s_max)^2  -  p V(x)
//
// s_1, s_2: the principal stretches of triangle t (singular values of its deformation gradient from the
// rest triangle, whose shape its three rest lengths fix), A_t its rest area, V the enclosed volume,
// p = 1. The penalty is the squared distance of the stretches to the allowed set, so its minimiser is
// the maximum-volume shape under the limit as k grows; k is set from the model's size so that the
// residual stretch a penalty leaves is a chosen small fraction.
#include <cstdint>
#include <vector>

#include "engine/core/sim_mesh.hpp"

namespace plushie {

// Rest shape of every triangle, derived once per rest-length change.
struct TriangleRest {
  std::vector<double> inv00, inv01, inv10, inv11;  // Dm^-1 of the rest triangle laid in 2D
  std::vector<double> area;                        // rest area, cm^2
  std::vector<double> vertex_area;                 // per vertex: a third of its triangles' rest areas

  void build(const SimMesh& mesh);
};

struct TensionFieldParams {
  double stretch_max = 1.0;  // allowed principal stretch (1 + the fabric's tolerance)
  double stiffness = 1.0;    // k
  double pressure = 1.0;     // p
};

// Energy and gradient at x (#V x 3, interleaved xyz, doubles). The gradient of pinned vertices is 0.
// face_grad is scratch (#F x 9). Returns E.
double tension_field_energy(const SimMesh& mesh, const TriangleRest& rest, const TensionFieldParams& params,
                            const std::vector<double>& x, std::vector<double>& grad, std::vector<double>& face_grad);
// Largest principal stretch over all triangles at x.
double max_principal_stretch(const SimMesh& mesh, const TriangleRest& rest, const std::vector<double>& x);

}  // namespace plushie
