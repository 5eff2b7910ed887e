#pragma once
// Where a view-plane stroke meets the model (paper, section 3.2: strokes are placed on the surface by
// casting rays from the view). The views are orthographic, so a ray through a view-plane point is that
// point: the query projects every 3D vertex into the view once, buckets the projected triangles on a
// uniform grid over the view plane (the acceleration structure: a point looks at its cell's triangles
// only), and per point returns the front-most triangle under it, with its barycentric weights, the
// pattern patch and triangle it comes from, and the (u, v) there through the pattern / 3D correspondence.
// The designer's hit test and the operations (cut, part) ask the same query, so a stroke drawn in the
// window and the same stroke replayed from a design file are classified alike.
//
// Reads the model's positions, triangles and pattern; writes only its own tables. Single-threaded.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/core/view.hpp"
#include "engine/geom/polyline.hpp"

namespace plushie {

struct SurfaceHit {
  bool hit = false;
  int32_t face = -1;                  // SimMesh face (the patches' triangles in pattern order)
  Eigen::Vector3d weights{0, 0, 0};   // barycentric, over the face's three vertices
  Eigen::Vector3d world{0, 0, 0};     // the point on the surface, world cm
  double depth = 0.0;                 // towards the viewer, view cm
  int32_t patch = -1;                 // pattern patch id
  int32_t patch_triangle = -1;        // index in that patch's triangles()
  Eigen::Vector2d uv{0, 0};           // pattern cm on that patch
};

class SurfaceQuery {
 public:
  SurfaceQuery(const Model& model, const View& view);
  // The front-most hit under a view-plane point (x right, y up, cm); hit = false off the model.
  SurfaceHit at(const Eigen::Vector2d& p) const;
  std::vector<SurfaceHit> along(const Polyline2& stroke) const;
  // Whether the point lies over the model's silhouette.
  bool over(const Eigen::Vector2d& p) const { return at(p).hit; }

 private:
  const Model& model_;
  std::vector<Eigen::Vector3d> seen_;  // each 3D vertex in view coordinates
  std::vector<int32_t> face_patch_, face_first_;  // per face: its patch's index, and that patch's first face
  std::vector<std::array<int32_t, 3>> face_corners_;  // per face: its pattern triangle's vertices
  Eigen::Vector2d lo_{0, 0};
  double cell_ = 1.0;
  int nx_ = 0, ny_ = 0;
  std::vector<int32_t> start_, faces_;  // faces by cell: faces_[start_[c], start_[c + 1])
};

}  // namespace plushie
