#pragma once
// Relaxation of a patch's interior after its outline moved: the least-squares Laplacian smoothing of the
// paper's equation 4, applied to the displacement d = v - v_before, with the boundary term's weight taken
// to infinity (the outline is held exactly where the fit put it):
//
//   argmin over free d of  sum_i | d_i - mean_{j in N(i)} d_j |^2     (all vertices i, fixed ones held)
//
// Why the displacement and not the positions: smoothing the positions themselves moves every interior
// vertex of a Delaunay mesh towards the uniform-weight (Tutte-like) layout, which folds triangles near
// concave parts of an outline (26 of 1,486 triangles flipped on examples/bear.json, even with the outline
// held still). Smoothing the displacement keeps the mesher's triangle quality and spreads each outline
// move smoothly over the patch, which is what equation 4 is for.
//
// The normal equations' matrix depends on the topology only, so it is factored once (CHOLMOD)
// and every later relax() is two back-substitutions. Eigen's sparse headers stay in laplacian.cpp.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace plushie {

class LaplacianRelaxer {
 public:
  // n vertices, triangles #T x 3, fixed[v] = 1 for vertices held in place (the outline).
  LaplacianRelaxer(int32_t n, const std::vector<std::array<int32_t, 3>>& triangles, const std::vector<uint8_t>& fixed);
  ~LaplacianRelaxer();
  LaplacianRelaxer(LaplacianRelaxer&&) noexcept;
  LaplacianRelaxer& operator=(LaplacianRelaxer&&) noexcept;

  // uv (#n) holds the moved fixed vertices; its free vertices are set to before + the smoothed displacement.
  void relax(const std::vector<Eigen::Vector2d>& before, std::vector<Eigen::Vector2d>& uv) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace plushie
