#pragma once
// The nearest point of a planar triangle mesh to a point of the plane: the triangle and the barycentric
// weights there. The mesh may be slightly folded (a fit step's moved patch) and the point may lie outside
// it. Serves an operation that meshes a patch afresh and carries the old shape and stress over to the new
// vertices and faces (create's remeshing fit steps; later cut and parts).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace plushie {

class TriangleLocator {
 public:
  // A uniform grid of the triangles' bounding boxes, cells of about `cell` (at most 2048 a side). The
  // locator keeps references: uv and tris must outlive it.
  TriangleLocator(const std::vector<Eigen::Vector2d>& uv, const std::vector<std::array<int32_t, 3>>& tris, double cell);

  struct Hit {
    int32_t triangle = -1;  // -1 only for an empty mesh or a non-finite point
    Eigen::Vector3d weights{1, 0, 0};
  };
  // Searched in growing rings of cells; among equally near triangles, the first found. Thread-safe.
  Hit locate(const Eigen::Vector2d& p) const;

 private:
  std::pair<int, int> cell_of(const Eigen::Vector2d& p) const;
  double distance(const Eigen::Vector2d& p, const std::array<int32_t, 3>& t, Eigen::Vector3d& w) const;

  const std::vector<Eigen::Vector2d>& uv_;
  const std::vector<std::array<int32_t, 3>>& tris_;
  Eigen::Vector2d lo_;
  double cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<int32_t> offset_, entries_;
};

}  // namespace plushie
