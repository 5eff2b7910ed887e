#pragma once
// What the 2D view draws of a piece, made once per document revision: its outline loops and a coarse
// triangulation of its region. The cloth mesh has tens of thousands of triangles a piece at a fine
// resolution; filling those one by one every frame cost the window most of its frame under a software
// renderer, where a few hundred triangles cover the same region.
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "engine/core/pattern.hpp"

namespace plushie::designer {

struct PieceShape {
  std::vector<std::vector<Eigen::Vector2d>> loops;   // boundary loops in (u, v): the outer one first
  std::vector<std::array<Eigen::Vector2d, 3>> fill;  // triangles covering the piece, counter-clockwise
  Eigen::AlignedBox2d box;                           // of the piece's (u, v), for a texture's mapping
};

// A piece with one outline is filled by a mesh of that outline with the largest triangles the mesher
// allows; one with holes (or an outline the mesher refuses) by its own triangles.
PieceShape piece_shape(const Patch& patch);

}  // namespace plushie::designer
