#pragma once
// What every surgery step returns beside its new pattern: per new patch, where its elements came from in
// the pattern it was made from. An operation composes these to carry what follows the pieces (3D
// positions, the solver's stress through SimMesh::face_origin, textures and print positions by id).
#include <cstdint>
#include <vector>

namespace plushie {

struct PatchMap {
  int32_t old_id = -1;                 // the old patch's id; -1 for a patch the step made
  std::vector<int32_t> vertex_from;    // per vertex: the old pattern vertex it is, -1 for a new one
  std::vector<int32_t> triangle_from;  // per triangle: the old triangle (old patch's triangles() order) it lies in, -1 for none
};

}  // namespace plushie
