#pragma once
// A design's state: the pattern (source of truth) and the 3D mesh compiled from it, whose positions are
// the simulation's current shape. Operations edit a copy of a Model and the engine swaps it in only when
// the operation completes (engine/op/runner.cpp), so a failure leaves the document as it was.
//
//   stroke --op.construct--> pattern (OpenMesh patches, seams) --compile()--> SimMesh (SoA, CSR)
//                                    ^                                          |
//                                    +---- op.fit (reshape 2D) <-- simulate ----+
//                                          update_rest_lengths()
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/pattern.hpp"
#include "engine/core/sim_mesh.hpp"

namespace plushie {

// A thin part's base vertex held on the body's surface (docs/ops/part.md): 3D vertex `vertex` sits where
// the body triangle through the 3D vertices `on` has barycentric `weights`, re-read whenever the body
// moves (Model::follow_attachments), so the part follows the body through every later operation. The
// triangle is named by its vertices, not its face index, so an edit that renumbers faces keeps it; an
// edit that renumbers vertices maps them.
struct Attachment {
  int32_t vertex = -1;
  std::array<int32_t, 3> on{-1, -1, -1};
  Eigen::Vector3d weights{1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0};
  std::string part;  // the part's name (Patch::part of its pieces)
};

class Model {
 public:
  Pattern pattern;
  SimMesh mesh;
  // The document's target cloth edge length (cm); 0 until the first operation chooses one.
  double edge_length = 0.0;
  // World position (cm) of the mesh's own origin: mesh positions are floats relative to it, so they keep
  // their precision wherever the user drew the model (a 1 mm toy 50 m from the world origin).
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();

  Eigen::Vector3d world(int32_t v) const {
    return origin + Eigen::Vector3d(mesh.x[v], mesh.y[v], mesh.z[v]);
  }
  void set_world(int32_t v, const Eigen::Vector3d& p) {
    const Eigen::Vector3d local = p - origin;
    mesh.x[v] = static_cast<float>(local.x());
    mesh.y[v] = static_cast<float>(local.y());
    mesh.z[v] = static_cast<float>(local.z());
  }

  // The model's size as docs/interface.md means it: its 3D bounding box's diagonal (cm; 0 when empty).
  double size() const;

  // Thin parts' base vertices held on the body (pinned in the mesh: compile() pins them).
  std::vector<Attachment> attachments;
  // Moves every attached vertex to its body point as the body is now, and pins it; returns the largest
  // move (cm). The runner calls it at each equilibrium until the parts stop moving.
  double follow_attachments();

  // Rebuilds the 3D topology from the pattern. mesh.x/y/z must already hold one position per 3D vertex
  // (pattern.num_vertices3d()); rest lengths are taken from the pattern.
  void compile();
  // Recomputes every rest length from the pattern geometry (after a fit step moved pattern vertices).
  // A 3D edge sewn from two pattern edges takes their mean.
  void update_rest_lengths();
  // Empty when the model keeps its invariants, otherwise the first one broken: the pattern's own
  // (Pattern::validity_problem), and a 3D mesh compiled from it: one finite position per 3D vertex, the
  // pattern's triangles through vertex3d, every pattern edge a 3D edge, a closed surface, positive rest
  // lengths. An empty model is valid. (engine/core/validity.cpp)
  std::string validity_problem() const;

 private:
  struct RestSource {
    int32_t patch_index, a, b, edge;
  };
  std::vector<RestSource> rest_sources_;
  std::vector<float> rest_count_;
};

}  // namespace plushie
