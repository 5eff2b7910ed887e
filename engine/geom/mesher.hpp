#pragma once
// Conforming constrained Delaunay meshing of a 2D region (CGAL's 2D mesher). This is the only translation
// unit that includes CGAL, so the heavy headers cost the build once.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace plushie {

struct PlanarMesh {
  std::vector<Eigen::Vector2d> vertices;
  std::vector<std::array<int32_t, 3>> triangles;  // counter-clockwise
};

// Meshes the inside of a simple polygon (counter-clockwise, not closed by a repeated point) with
// triangles whose edges are at most about `max_edge` and whose angles are at least about 20 degrees.
// The polygon's points are kept; the mesher may add points on its edges. A region of more than 20k
// expected vertices is seeded with well-spaced points first (poisson_disk_fill), for speed.
// No interior edge joins two outline vertices (such chords are split at their midpoints), so that two
// copies of the mesh sewn along the outline make a manifold surface.
// Throws std::length_error when the mesh would need more than `max_vertices` vertices.
PlanarMesh mesh_polygon(const std::vector<Eigen::Vector2d>& outline, double max_edge,
                        size_t max_vertices = SIZE_MAX);

// Points inside a simple polygon (counter-clockwise), each at least `r` from every other and at least
// `clearance` (>= r) from the polygon's points, nearly as many as fit: Bridson's dart throwing (2007), grown
// from every polygon point, with a fixed-seed generator (the same points on every run). Empty when the
// grid it needs would have more than `max_cells` cells (a thin region across a large box) or 2^30, or
// the arguments make no sense (a point or the clearance not finite). mesh_polygon seeds a large region with these before CGAL refines it.
std::vector<Eigen::Vector2d> poisson_disk_fill(const std::vector<Eigen::Vector2d>& outline, double r, double clearance,
                                               size_t max_cells = SIZE_MAX);

// The seeds mesh_polygon inserts before refining: poisson_disk_fill at half the edge bound, 0.72 of it
// clear of the outline's points, when the region expects more than 20k vertices (2 A / (sqrt(3) h^2))
// and at most 1M, twice that fits in `max_vertices`, and no outline segment is longer than the bound
// (about: 1.018 of it); empty otherwise.
std::vector<Eigen::Vector2d> mesher_seeds(const std::vector<Eigen::Vector2d>& outline, double max_edge,
                                          size_t max_vertices = SIZE_MAX);

// Renumbers the vertices along a Hilbert curve over the plane and sorts the triangles by their first
// vertex in that order, so that the solver's per-vertex and per-face passes read memory nearly in order.
// The mesh itself (points, triangles, their orientation) is unchanged.
void order_for_locality(PlanarMesh& mesh);

// Splits every interior edge whose two ends lie on the outline (`on_outline`, resized with the mesh).
void split_outline_chords(PlanarMesh& mesh, std::vector<uint8_t>& on_outline);

}  // namespace plushie
