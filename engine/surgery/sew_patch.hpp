#pragma once
// Pattern surgery: splitting boundary edges and sewing a new patch onto open boundary edges. A cut closes
// each loop so (its cap, engine/surgery/cross_section.hpp, sewn to the body's cut edges); a fat part sews
// its two sides into the hole it opens.
//
//   pattern ──split_boundary_edges──> the same pattern with points added on some boundary edges (both
//                                     sides of a sewn edge split alike, seams kept paired)
//           ──sew_patch──> a new patch whose outline vertices are 3D vertices of those edges, sewn to them
//
// Each returns the new pattern and maps from its elements to the old ones (patch_map.hpp); neither moves a
// (u, v) that was there, so what a step does not touch keeps its place bit for bit. Each takes the pattern
// by value: a caller done with the old one moves it in, and the patches a step does not touch are moved
// on, not copied.
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "engine/core/pattern.hpp"
#include "engine/surgery/patch_map.hpp"

namespace plushie {

// The pattern's boundary edges by their 3D ends, directed as their patch's boundary runs (its inside on
// the left): (a, b) -> the patch index and its pattern vertices (pa, pb), and whether a seam sews it.
class BoundaryEdges {
 public:
  struct Edge {
    int32_t patch = -1;  // index in pattern.patches
    int32_t from = -1, to = -1;
    bool sewn = false;
  };
  explicit BoundaryEdges(const Pattern& pattern);
  // The boundary edge that runs from 3D vertex a to b, or nullptr.
  const Edge* find(int32_t a, int32_t b) const;

 private:
  static uint64_t key(int32_t a, int32_t b) { return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b); }
  std::unordered_map<uint64_t, Edge> edges_;
};

// Points to add on one boundary edge: the one from 3D vertex a to b, at fractions in (0, 1) from a,
// ascending.
struct EdgeSplit {
  int32_t a = -1, b = -1;
  std::vector<double> at;
};

struct SplitEdges {
  Pattern pattern;
  // The new 3D vertices, numbered from the old pattern's num_vertices3d() in the order of the splits and
  // their fractions: each at fraction t along the old 3D edge (a, b).
  std::vector<int32_t> edge_a, edge_b;
  std::vector<double> edge_t;
  std::vector<PatchMap> patches;  // per patch (the same order and ids): new points are appended, vertex_from -1
};

// Adds the points: the triangle on each split edge becomes a fan from its third corner. A sewn edge's
// partner (the other side of its seam, which runs b to a) is split at the same points, each new vertex
// entering both seam sides between its ends, so every seam stays paired. Throws std::invalid_argument
// for an edge that is not on the boundary, a fraction outside (0, 1) or not ascending, or an edge given
// twice.
SplitEdges split_boundary_edges(Pattern pattern, const std::vector<EdgeSplit>& splits);

struct SewnPatch {
  Pattern pattern;                     // the old patches (unchanged, same order), the new one last
  std::vector<int32_t> new_vertices;   // per new 3D vertex (from the old num_vertices3d()): its vertex in the new patch
  std::vector<int32_t> seams;          // the new seams' ids, in the order of the patch's outline
};

// Sews `patch` (its id and name set, counter-clockwise seen from outside) onto the pattern. Its outline
// vertices carry the 3D vertex each is sewn to (Patch::vertex3d), or -1; every other vertex -1 (each -1 a
// new 3D vertex, numbered in vertex order). Each outline edge p -> q between two sewn vertices must have
// an open (unsewn) boundary edge of the pattern running the other way, from q's 3D vertex to p's (both
// pieces seen from outside); an outline edge with a new end stays open, for a later patch to be sewn onto
// (a fat part's back onto its front). One seam per run of the outline along one patch, a run all round
// split in two at its middle so that each seam is an open run; side 0 on the new patch. Throws
// std::invalid_argument when the patch does not fit so.
SewnPatch sew_patch(Pattern pattern, Patch patch);

}  // namespace plushie
