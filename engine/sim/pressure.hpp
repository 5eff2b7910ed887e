#pragma once
#include "engine/sim/workspace.hpp"

namespace plushie {

// Fills ws.face_n* and ws.face_area from the current positions.
void compute_face_geometry(const SimMesh& mesh, SimWorkspace& ws);
// Equation 1: every free vertex moves by alpha times the area-weighted mean of its faces' unit normals.
void apply_pressure(SimMesh& mesh, const SimWorkspace& ws, float alpha);

}  // namespace plushie
