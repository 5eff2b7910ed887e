#pragma once
// The smooth display surface: Loop subdivision of the cloth mesh with OpenSubdiv's Far refiner (the only
// translation unit that includes OpenSubdiv). The topology refiner is built when the mesh's triangles
// change (an operation finished); every frame only the positions are refined, level by level.
//
// Far's uniform refinement keeps each vertex's child at the same index and puts edge children after
// them, and it emits the four children of each face together, so a refined face's original face is
// index >> (2 x level) and a chain of original vertices (a seam) maps to a chain of refined ones.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/core/sim_mesh.hpp"

namespace plushie::gui {

class DisplaySurface {
 public:
  DisplaySurface();
  ~DisplaySurface();

  // level 0-3; capped so that the refined surface has at most max_faces triangles.
  void update(const SimMesh& mesh, const Eigen::Vector3d& origin, int level, int64_t max_faces = 1'500'000);

  int level() const { return level_; }
  const std::vector<float>& positions() const { return positions_; }  // world cm, xyz per refined vertex
  const std::vector<float>& normals() const { return normals_; }
  const std::vector<uint32_t>& triangles() const { return triangles_; }  // 3 per refined face
  bool topology_changed() const { return topology_changed_; }            // in the last update()
  // The refined vertices along a chain of original vertices joined by mesh edges.
  std::vector<uint32_t> refine_chain(const std::vector<int32_t>& chain) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int level_ = 0;
  bool topology_changed_ = false;
  std::vector<float> positions_, normals_;
  std::vector<uint32_t> triangles_;
};

}  // namespace plushie::gui
