#pragma once
// Carrying a patch's shape and stress onto a new mesh of it (create's remeshing fit steps and its fine
// level; any operation that meshes a region afresh): where each new vertex and triangle lies on the patch
// as it was, through the (u, v) plane.
//
// Reads the old patch's (u, v) and triangles and the new mesh; writes only its own result. Each point is
// located on its own (TBB), so the result does not depend on the thread count.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/surgery/patch_map.hpp"

namespace plushie {

struct Relocation {
  std::vector<int32_t> triangle;         // per new vertex: the old triangle it lies in (the nearest for a point outside)
  std::vector<Eigen::Vector3d> weights;  // ... and its barycentric weights there
  std::vector<int32_t> under;            // per new triangle: the old triangle under its centroid
};

// old_uv: the old patch's (u, v), as a fit step may have moved them; cell: the locator's grid spacing (about
// two edges). Throws std::invalid_argument for a non-finite point.
Relocation relocate(const std::vector<Eigen::Vector2d>& old_uv, const std::vector<std::array<int32_t, 3>>& old_tris,
                    const std::vector<Eigen::Vector2d>& points, const std::vector<std::array<int32_t, 3>>& triangles,
                    double cell);

// A relocated point's place on the model: its old triangle's corners on `patch`, weighted.
Eigen::Vector3d world_on(const Model& model, const Patch& patch, const std::array<int32_t, 3>& old_triangle,
                         const Eigen::Vector3d& weights);

// Per patch id, the index of its first face in the model's SimMesh (Model::compile puts the faces in the
// patches' order): new faces name old ones so in SimMesh::face_origin.
std::map<int32_t, int32_t> first_faces(const Pattern& pattern);

// SimMesh::face_origin for a pattern made from `old` by a cut (cut_pattern's maps) and then a split
// (split_boundary_edges' maps): per face of `now`, the old face it lies in; -1 for the faces of the patches
// added after those (a cut's caps, a part's pieces).
std::vector<int32_t> face_origin(const Pattern& old, const std::vector<PatchMap>& cut, const std::vector<PatchMap>& split,
                                 const Pattern& now);

}  // namespace plushie
