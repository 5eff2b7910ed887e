#pragma once
// The flat, struct-of-arrays 3D cloth mesh that the simulation kernels stream through. It is compiled from
// the pattern (engine/core/model.cpp) and never edited in place: operations edit the pattern's OpenMesh
// topology and recompile. Only positions change between compilations, and rest lengths when a fit step
// reshapes the pattern.
//
//   vertices   x[v], y[v], z[v]            #V floats each, cm
//   faces      tri[f]                      #F x 3 vertex ids, counter-clockwise seen from outside
//   edges      edge_v0[e] < edge_v1[e]     #E unique undirected edges
//              edge_f0[e], edge_f1[e]      the faces on either side (-1 where an edge has one face)
//              rest[e]                     rest length from the pattern geometry, cm
//   CSR        vf_offset[v]..vf_offset[v+1]  into vf_face: faces around v, ascending
//              ve_offset[v]..ve_offset[v+1]  into ve_edge: edges around v, ascending, encoded e*2+side
//                                            (side 0: v is edge_v0[e], side 1: v is edge_v1[e])
//   colours    color_offset[c]..color_offset[c+1] into color_vertex: vertices of colour c, ascending; no
//              two vertices of one colour share an edge (greedy colouring in vertex order), so a colour
//              can be updated in parallel, Gauss-Seidel style, without races
//   pinned[v]  1 where the simulation must not move v (positional constraints of later operations)
//   seam[e]    1 where edge e is sewn (it comes from two patch boundaries, or twice from one for a dart);
//              set by Model::compile, empty for a mesh built without a pattern
//   face_origin[f]  after an operation meshed the pattern afresh: the face of the previous topology that
//              f lies on (-1: none), so a solver can carry its per-face state over; empty otherwise
//              (build_topology clears it; a solver's reset consumes it)
//   face_stress[9g..9g+8]  the cloth's stress at the last equilibrium on face g of the topology it was
//              stored on (the one face_origin refers to, when an operation set it): a 3x3 map of 3D
//              tangent vectors, row-major, so it depends on no face's rest frame and survives new rest
//              lengths; empty when there is none. The runner stores it after each operation, the next
//              operation's first reset reads it through face_origin (a cut's kept faces keep their stress)
#include <array>
#include <cstdint>
#include <vector>

namespace plushie {

struct SimMesh {
  std::vector<float> x, y, z;
  std::vector<std::array<int32_t, 3>> tri;
  std::vector<int32_t> edge_v0, edge_v1, edge_f0, edge_f1;
  std::vector<float> rest;
  std::vector<int32_t> vf_offset, vf_face;
  std::vector<int32_t> ve_offset, ve_edge;
  std::vector<int32_t> color_offset, color_vertex;
  std::vector<uint8_t> pinned;
  std::vector<uint8_t> seam;
  std::vector<int32_t> face_origin;
  std::vector<float> face_stress;

  int32_t num_vertices() const { return static_cast<int32_t>(x.size()); }
  int32_t num_faces() const { return static_cast<int32_t>(tri.size()); }
  int32_t num_edges() const { return static_cast<int32_t>(edge_v0.size()); }
  int32_t num_colors() const { return static_cast<int32_t>(color_offset.size()) - 1; }
  // The edge joining a and b, or -1.
  int32_t find_edge(int32_t a, int32_t b) const;
  // The vertex at the other end of edge code ve_edge[k] (e*2+side).
  int32_t other_end(int32_t code) const { return (code & 1) ? edge_v0[code >> 1] : edge_v1[code >> 1]; }

  // Builds edges and both CSR adjacencies from tri; x/y/z must already hold #V positions. Rest lengths are
  // set to the current 3D lengths (callers then overwrite them from the pattern).
  void build_topology();

  double mean_rest_length() const;
  // Largest (length / rest - 1) over all edges; 0 when nothing is stretched.
  double max_stretch() const;
  // Signed volume enclosed by the (closed) surface, cm^3.
  double volume() const;
  bool all_finite() const;
};

}  // namespace plushie
