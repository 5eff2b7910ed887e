#pragma once
// A two-sided pattern from one planar mesh: the front patch as meshed, the back its mirror image, sewn
// along the rim by two seams. Create builds its pillow with these (and its remeshed fit steps replace the
// pillow in place); tests and benchmarks build a flat pillow without any operation.
//
//   planar mesh ──make_two_sided──> front (u, v) + back (-u, v), rim vertices shared in 3D
//               ──install_two_sided──> pattern (2 patches, 2 rim seams) + 3D positions ──Model::compile()
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/core/view.hpp"
#include "engine/geom/mesher.hpp"
#include "engine/geom/polyline.hpp"

namespace plushie {

// A front patch point's place on the back patch: its mirror image (u -> -u).
inline Eigen::Vector2d mirrored(const Eigen::Vector2d& p) { return {-p.x(), p.y()}; }

// The two patches cut from one planar mesh, before they enter a model.
struct TwoSided {
  Patch front, back;
  std::vector<int32_t> rim;      // the front's outline (CCW); the back's is the same vertex ids
  std::vector<int32_t> back_v3;  // 3D vertex of each back vertex (the rim's are the front's)
  int32_t num_vertices3d = 0;    // front vertices, then the back's interior ones
};

// Front: the mesh as meshed (3D vertex i for vertex i). Back: its mirror image (u -> -u) with reversed
// triangles, so both read counter-clockwise from the fabric's outside; its rim vertices share the front's
// 3D vertices, its interior ones come after. Throws InputError when the region has more than one outline.
TwoSided make_two_sided(const PlanarMesh& pm, int32_t front_id, int32_t back_id);

// Puts the two patches and their rim seams into the model, in place of any patch or seam with the same
// ids (a remeshed fit step keeps its ids), sets the 3D positions (world, one per 3D vertex) and compiles.
// The pillow is the whole model: its 3D ids start at 0 and its positions replace the mesh's, so the model
// may hold no other patch (std::logic_error otherwise); the cut and part operations edit it afterwards
// through the surgery layer.
// The rim is split into two seams at its highest and lowest points in v, so each seam is an open run;
// seam_ids[0] runs from the top down the front's outline order, seam_ids[1] back up.
void install_two_sided(Model& model, TwoSided sides, const std::vector<Eigen::Vector2d>& uv,
                       const std::vector<Eigen::Vector3d>& world, std::array<int32_t, 2> seam_ids);

// Adds the two patches to a pattern that holds others (a thin part's pocket beside the body): their 3D
// ids moved past the pattern's, the rim sewn by two seams, next ids advanced. The seams meet at the rim's
// highest and lowest points as install_two_sided's do, or at the two front vertices split_at (a thin
// part's base ends: seam_ids[0] then runs from split_at[0] to split_at[1] in the rim's order). The caller
// appends the new 3D positions (front vertices, then the back's inner ones). std::logic_error for a patch
// or seam id in use.
void append_two_sided(Pattern& pattern, TwoSided sides, const std::vector<Eigen::Vector2d>& uv,
                      std::array<int32_t, 2> seam_ids, std::array<int32_t, 2> split_at = {-1, -1});

// A flat pillow: the outline (CCW, view-plane cm) resampled and meshed at edge_length, both sides in the
// plane through the world origin facing the view, with rest lengths from the pattern; patch ids 0 and 1,
// seam ids 1 and 2. The model's origin is the outline's centre. For tests and benchmarks.
Model flat_pillow(const Polyline2& outline, double edge_length, const View& view = View{});

}  // namespace plushie
