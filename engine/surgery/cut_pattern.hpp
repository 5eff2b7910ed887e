#pragma once
// Pattern surgery: cutting the whole pattern along a surface given by a side per 3D vertex (> 0 kept,
// < 0 removed, never 0: engine/query/sweep_cut.hpp's sweep_sides). Every pattern triangle is kept, dropped,
// or split where the surface crosses its edges: the crossing on an edge is where the side interpolates to
// zero, the same point for every pattern edge sewn onto that 3D edge, so the two sides of a seam are cut
// at the same place and stay paired. Vertices and triangles away from the cut keep their (u, v) exactly.
// Each seam keeps the runs of it that survive, a run ending at its crossing (a seam cut twice becomes two
// seams; the first run keeps the id). A patch left in several pieces keeps its id for the largest; the
// others take new ids (docs/interface.md). Every edit is returned with maps from the new elements to the
// old ones, which an operation uses to carry what follows the pieces (positions, stress, textures).
//
// The result is open along the cut (its new boundary edges are not sewn) until the operation sews
// something there; everything else of Pattern::validity_problem holds.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/core/pattern.hpp"
#include "engine/surgery/patch_map.hpp"

namespace plushie {

struct PatternCut {
  Pattern pattern;  // what stays; next_patch_id and next_seam_id advanced past any new ids

  // Per new 3D vertex: the old 3D vertex it is, or -1 for a crossing of the old 3D edge
  // (crossing_lo, crossing_hi), at crossing_t from lo to hi (lo < hi).
  std::vector<int32_t> vertex3d_from;
  std::vector<int32_t> crossing_lo, crossing_hi;
  std::vector<double> crossing_t;

  // Per new patch, in pattern.patches order: the old patch's id, and per vertex the old pattern vertex
  // it is (-1: a crossing), per triangle the old triangle (in the old patch's triangles() order) it lies in.
  std::vector<PatchMap> patches;
  std::vector<int32_t> seam_from;  // per new seam: the old seam's id

  // The cut's open edges: per new patch, its boundary edges (pattern vertex pairs, in the patch's
  // boundary direction) whose two ends are both crossings.
  std::vector<std::vector<std::array<int32_t, 2>>> open_edges;
};

// sides: one per old 3D vertex (pattern.num_vertices3d()), none zero. Throws std::invalid_argument when
// they do not fit the pattern.
PatternCut cut_pattern(const Pattern& pattern, const std::vector<double>& sides);

// The new 3D positions: each old vertex's own, each crossing where it lies on its old edge.
std::vector<Eigen::Vector3d> carried_positions(const PatternCut& cut, const Model& old);

}  // namespace plushie
