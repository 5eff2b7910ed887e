#pragma once
#include "engine/sim/workspace.hpp"

namespace plushie {

// Fills ws.edge_w (A(left) + A(right)) and ws.vertex_wsum from ws.face_area.
void compute_edge_weights(const SimMesh& mesh, SimWorkspace& ws);
// One Jacobi iteration of equations 2 and 3: edges longer than their rest length pull their ends together;
// shorter (compressed) edges do nothing.
void stretch_iteration(SimMesh& mesh, SimWorkspace& ws, float beta);
// The same update as a colour-by-colour Gauss-Seidel sweep: each vertex reads its neighbours' newest
// positions. Converges faster per sweep, and tolerates over-relaxation (beta up to about 2).
// stretched_only: weight the stretched edges equally and average over them only (instead of the paper's
// area weights over all incident edges; ws is then not read), so one over-long short edge among long
// slack ones is corrected at full strength; the projection uses it.
void stretch_sweep(SimMesh& mesh, const SimWorkspace& ws, float beta, bool stretched_only = false);

}  // namespace plushie
