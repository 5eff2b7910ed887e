#pragma once
// A pull's edit of the pattern (paper, section 3.2 "Pull"; the peeling interface of Igarashi et al.
// 2005): a seam vertex is moved in each of its pattern copies' own boundary frame (along the boundary and
// outward), and the seam around it follows with a smooth fall-off over a stretch that grows with the
// drag. The pull ops (3D and 2D) share it.
//
// What it reads and writes: the start model's pattern (uv, boundary loops, seams) and 3D positions (the
// seams' lengths and directions), once when built; apply() writes a copy of the start pattern with the
// edit, the interiors of the patches it touches relaxed (equation 4: each interior vertex takes the
// smoothed displacement of the boundary, engine/geom/laplacian). Everything runs on the calling thread;
// no result depends on the thread count.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/geom/laplacian.hpp"

namespace plushie::fit {

// How far along the seams a pull reaches, from how far the grabbed point is dragged: the farther the
// drag, the longer the stretch of seam that moves (the peeling interface). At least a few cloth edges.
double peel_reach(double drag_distance, double edge_length);
// The fall-off over that stretch: 1 at the grabbed vertex, 0 from `reach` on, smooth (C1) between.
double peel_weight(double distance, double reach);

struct PeeledVertex {
  int32_t patch = -1;     // patch id
  int32_t vertex = -1;    // pattern vertex
  double weight = 0.0;    // its share of the move
  Eigen::Vector2d along{0, 0}, out{0, 0};  // its boundary frame in the start pattern (unit)
};

class PeelingEdit {
 public:
  // vertex3d: the grabbed 3D vertex (on a seam); tangent: the seam's direction there in 3D, which fixes
  // which way "along" points on every copy; reach: peel_reach's. Vertices held by attachments (a thin
  // part's base) do not move.
  // relaxers: the touched pieces' relaxers by patch id, kept across edits of one pattern (a drag's
  // targets: they depend on the pieces' triangles alone); null: made afresh.
  using Relaxers = std::map<int32_t, std::shared_ptr<const LaplacianRelaxer>>;
  PeelingEdit(const Model& start, int32_t vertex3d, const Eigen::Vector3d& tangent, double reach,
              Relaxers* relaxers = nullptr);

  // The start pattern with every peeled vertex moved by weight x (along x its along + out x its out),
  // cm, and the touched patches' interiors relaxed, written into `out`: the start pattern or an earlier
  // result of this edit (only the touched patches' uv are written). The reason, and `out` untouched,
  // when a touched piece would fold or cross itself.
  std::string apply(Pattern& out, double along, double outward) const;

  const std::vector<PeeledVertex>& peeled() const { return peeled_; }
  double reach() const { return reach_; }
  // The grabbed vertex's frame in one of its copies (the first: the lowest patch id).
  const PeeledVertex& grabbed() const { return peeled_.front(); }

 private:
  struct Touched {
    std::vector<Eigen::Vector2d> uv0;         // the start pattern's uv
    std::vector<size_t> peeled;               // indices into peeled_
    std::map<int32_t, size_t> by_vertex;      // pattern vertex -> index into peeled_
    bool may_touch = false;                   // carries a dart (its slit's sides lie on each other)
    std::shared_ptr<const LaplacianRelaxer> relaxer;  // its boundary held
  };
  double reach_ = 0.0;
  std::vector<PeeledVertex> peeled_;  // the grabbed vertex's copies first
  std::map<int32_t, Touched> touched_;  // by patch id
  std::vector<Seam> start_seams_;
  // Per seam (index) whose side 1 is balanced against side 0: its peeled inner vertices, their outward move per cm.
  std::vector<std::pair<size_t, std::vector<std::pair<int32_t, Eigen::Vector2d>>>> balanced_;
  Eigen::Vector2d start_uv(const Pattern& out, int32_t patch, int32_t vertex) const;
  Eigen::Vector2d base_of(int32_t patch, int32_t vertex, double along, double outward) const;
};

}  // namespace plushie::fit
