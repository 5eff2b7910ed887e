#pragma once
// Where a stroke swept along the view direction cuts the model (paper, section 3.2 "Cut": the stroke,
// extruded away from the viewer, is a surface, and the cut is its intersection with the mesh). Each 3D
// vertex gets its side of the swept surface: its signed distance, in the view plane, to the stroke (> 0 on
// the stroke's left, which a cut keeps); each mesh edge whose ends lie on different sides is crossed once,
// where that distance interpolates to zero along it; and the crossed edges, face by face, form the loops
// of the cut. A loop passes through seams from one patch into the next as the 3D mesh does.
//
// Reads the model's positions and topology; writes only what it returns. Single-threaded.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/core/view.hpp"
#include "engine/geom/polyline.hpp"

namespace plushie {

// Each 3D vertex's side of the stroke swept along the view: its signed view-plane distance to the stroke
// (an open curve; > 0 on its left). A vertex nearer than `min_gap` to the surface is pushed to min_gap
// on its side, so no crossing falls closer than about min_gap to a vertex (no sliver where the cut is
// inserted into the triangles).
std::vector<double> sweep_sides(const Model& model, const View& view, const Polyline2& stroke, double min_gap);

struct SweepCrossing {
  int32_t edge = -1;               // the SimMesh edge crossed
  double t = 0.0;                  // where along it: 0 at edge_v0, 1 at edge_v1
  Eigen::Vector3d world{0, 0, 0};  // the crossing point, world cm
  double along = 0.0;              // arc length along the stroke to the crossing's projection, cm
  double depth = 0.0;              // its view depth (towards the viewer), cm
};

// One loop of the cut: the crossings in order, face by face, each face's kept corner(s) on the same side
// of the walk (seen from outside, the kept side on the left); closed on a closed mesh.
struct SweepLoop {
  std::vector<SweepCrossing> crossings;
  std::vector<int32_t> faces;  // faces[i] holds crossings[i] and crossings[i + 1] (wrapping when closed)
  bool closed = false;
};

// The loops where the surface with these sides (sweep_sides) cuts the mesh. stroke and view place each
// crossing along the stroke; sides must have one value per 3D vertex, none zero.
std::vector<SweepLoop> sweep_loops(const Model& model, const View& view, const Polyline2& stroke,
                                   const std::vector<double>& sides);

}  // namespace plushie
