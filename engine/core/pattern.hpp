#pragma once
// The 2D cloth pattern: the design's source of truth. The 3D mesh is compiled from it (model.hpp).
//
// A Patch is a piece of fabric: a 2D triangle mesh in OpenMesh (the editable topology operations
// navigate: halfedges, boundary loops), with positions (u, v, 0) in cm, triangles counter-clockwise when
// the fabric is seen from its outer (right) side, and a per-vertex property mapping each pattern vertex to
// the 3D vertex it becomes once sewn. Vertices on a seam map several pattern vertices to one 3D vertex.
//
// A Seam sews two runs of boundary vertices together point by point: side 0's i-th vertex meets side 1's
// i-th vertex (both map to the same 3D vertex). A dart is a seam whose two sides lie on one patch.
#include <Eigen/Core>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace plushie {

struct PatchTraits : OpenMesh::DefaultTraitsDouble {};
using PatchMesh = OpenMesh::TriMesh_ArrayKernelT<PatchTraits>;

class Patch {
 public:
  int32_t id = 0;
  std::string name;
  // The toy part this piece belongs to ("body", "ear-1", ...): seams within a part close it, seams
  // between parts attach them (the sewing order, engine/print).
  std::string part = "body";

  Patch();
  // Copies are deep; moves hand the mesh over (OpenMesh's kernel has no move of its own, so a Patch that
  // held it by value copied 100k-vertex meshes wherever it was moved). A moved-from Patch may only be
  // assigned to or destroyed.
  Patch(const Patch& other);
  Patch(Patch&&) noexcept = default;
  Patch& operator=(const Patch& other);
  Patch& operator=(Patch&&) noexcept = default;
  ~Patch() = default;
  // Builds a patch from flat arrays: uv #N, triangles #T (CCW), vertex3d #N.
  static Patch from_triangles(int32_t id, std::string name, const std::vector<Eigen::Vector2d>& uv,
                              const std::vector<std::array<int32_t, 3>>& triangles,
                              const std::vector<int32_t>& vertex3d);

  int32_t num_vertices() const { return static_cast<int32_t>(mesh_->n_vertices()); }
  int32_t num_triangles() const { return static_cast<int32_t>(mesh_->n_faces()); }
  Eigen::Vector2d uv(int32_t i) const;
  void set_uv(int32_t i, const Eigen::Vector2d& p);
  int32_t vertex3d(int32_t i) const;
  void set_vertex3d(int32_t i, int32_t v3);
  std::vector<Eigen::Vector2d> all_uv() const;
  void set_all_uv(const std::vector<Eigen::Vector2d>& uv);
  std::vector<std::array<int32_t, 3>> triangles() const;

  // Boundary loops as vertex indices: the outer loop first (counter-clockwise), then holes (clockwise).
  std::vector<std::vector<int32_t>> boundary_loops() const;
  std::vector<uint8_t> boundary_flags() const;  // 1 for vertices on any boundary loop
  double area() const;                           // sum of signed triangle areas, cm^2

  // Empty when the patch can be cut from fabric; otherwise what is wrong with it (a flipped or degenerate
  // triangle, a self-intersecting outline). outline_may_touch: the patch carries a dart not yet opened
  // (a slit), whose two sides lie on each other, so its loops are not checked for self-contact.
  std::string validity_problem(bool outline_may_touch = false) const;

  const PatchMesh& mesh() const { return *mesh_; }
  PatchMesh& mesh() { return *mesh_; }

 private:
  std::unique_ptr<PatchMesh> mesh_;  // never null but in a moved-from Patch
  OpenMesh::VPropHandleT<int32_t> vertex3d_;
};

enum class SeamKind { Seam, Dart };

struct SeamSide {
  int32_t patch = 0;                // patch id
  std::vector<int32_t> vertices;    // pattern vertex indices along the seam, in sewing order
};

struct Seam {
  int32_t id = 0;
  SeamKind kind = SeamKind::Seam;
  std::array<SeamSide, 2> sides;
};

struct Pattern {
  std::vector<Patch> patches;
  std::vector<Seam> seams;
  int32_t next_patch_id = 0;
  int32_t next_seam_id = 1;

  const Patch& patch(int32_t id) const;  // by id; throws std::out_of_range
  Patch& patch(int32_t id);
  int32_t num_vertices3d() const;        // 1 + largest vertex3d over all patches
  // Length of one seam side along the pattern (polyline through its vertices), cm.
  double side_length(const SeamSide& side) const;
  // Largest |L0 - L1| / max(L0, L1) over all seams: 0 when every seam can be sewn exactly.
  double max_seam_mismatch() const;
  // Empty when the pattern keeps its invariants, otherwise the first one broken: patch and seam ids
  // unique and below next_*_id; every patch cuttable (Patch::validity_problem; a patch with a dart may
  // have its outline touch itself, the slit); 3D ids contiguous, a shared 3D vertex only on boundaries
  // and only where seams sew those pattern vertices together; each seam side a run along its patch's
  // boundary, both sides of equal counts sewing the same 3D vertices, a dart's on one patch; every
  // boundary edge sewn once (the toy is closed). A part held to the body by pins (not sewn) is a closed
  // pocket of its own and keeps the same rules.
  std::string validity_problem() const;
};

}  // namespace plushie
