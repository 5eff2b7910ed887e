#pragma once
#include "engine/core/sim_mesh.hpp"

namespace plushie {

// Taubin's lambda|mu smoothing of the 3D positions (pairs of passes, weights 0.5 and -0.53), pinned
// vertices held: removes the facets of a shape interpolated from a coarser mesh without shrinking it.
void smooth_facets(SimMesh& m, int pairs);

}  // namespace plushie
