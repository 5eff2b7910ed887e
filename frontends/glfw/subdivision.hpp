#pragma once
// The smooth display surface: Loop subdivision of the cloth mesh with OpenSubdiv's Far refiner (the only
// translation unit that includes OpenSubdiv). The topology refiner is built when the mesh's triangles
// (or the texture coordinates' layout) change; otherwise only the positions are refined, level by level.
//
// Far's uniform refinement keeps each vertex's child at the same index and puts edge children after
// them, and it emits the four children of each face together, so a refined face's original face is
// index >> (2 x level) and a chain of original vertices (a seam) maps to a chain of refined ones
// (tests/gui/surface.cpp checks both).
//
// Texture coordinates are face-varying: a vertex on a seam has one (u, v) in each of its two patches.
// With them, the drawn vertices are the refined face-varying values (a seam vertex appears once per
// patch), each carrying its refined vertex's position and normal.
#include <Eigen/Core>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "engine/core/sim_mesh.hpp"

namespace plushie::gui {

struct SurfaceUV {
  std::vector<float> values;  // (u, v) per value
  std::vector<int> corners;   // per original face, 3 value indices
  bool operator==(const SurfaceUV&) const = default;
};

class DisplaySurface {
 public:
  DisplaySurface();
  ~DisplaySurface();

  // level 0-3, capped so that the refined surface has at most max_faces triangles; uv may be null.
  void update(const SimMesh& mesh, const Eigen::Vector3d& origin, int level, const SurfaceUV* uv = nullptr,
              int64_t max_faces = 1'500'000);

  int level() const { return level_; }
  // What is drawn: per drawn vertex xyz (world cm), unit normal, and (u, v) when texture coordinates
  // were given; triangles index the drawn vertices, 3 per refined face, in refined face order.
  const std::vector<float>& positions() const { return positions_; }
  const std::vector<float>& normals() const { return normals_; }
  const std::vector<float>& uvs() const { return uvs_; }
  const std::vector<uint32_t>& triangles() const { return triangles_; }
  // Per refined vertex, xyz (world cm).
  const std::vector<float>& vertex_positions() const { return vertex_positions_; }
  // The refined vertices (indices into vertex_positions) along a chain of original vertices joined by
  // mesh edges.
  std::vector<uint32_t> refine_chain(const std::vector<int32_t>& chain) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int level_ = 0;
  std::vector<float> positions_, normals_, uvs_, vertex_positions_;
  std::vector<uint32_t> triangles_;
};

// What the window draws of one refined shape: a copy, so it can be made on another thread.
struct SurfaceArrays {
  uint64_t serial = 0;        // the request it answers
  uint64_t doc_revision = 0;  // the document revision whose pattern it was made with (~0: a new topology)
  int level = 0;
  std::vector<float> positions, normals, uvs, face_rgb;  // face_rgb: RGBA per original face
  std::vector<uint32_t> triangles;
  std::vector<float> seam_xyz;  // pairs of points along the seams, on the refined surface
};

struct SurfaceRequest {
  std::shared_ptr<const SimMesh> mesh;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  int level = 0;
  std::shared_ptr<const SurfaceUV> uv;         // null: none
  std::vector<std::vector<int32_t>> seams;     // chains of mesh vertices
  std::vector<float> face_rgb;                 // RGBA per original face, passed through to the arrays
  uint64_t doc_revision = 0;
};

// Refines shapes on its own thread, so a new shape never costs the window a frame: request() replaces
// whatever was still waiting (only the newest shape matters) and latest() returns the newest arrays made.
class SurfaceWorker {
 public:
  SurfaceWorker();
  ~SurfaceWorker();
  uint64_t request(SurfaceRequest r);  // its serial
  std::shared_ptr<const SurfaceArrays> latest() const;
  void wait(uint64_t serial) const;    // until the arrays of that request (or a later one) exist

 private:
  void run();
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  std::optional<SurfaceRequest> pending_;
  uint64_t next_serial_ = 0, pending_serial_ = 0;
  std::shared_ptr<const SurfaceArrays> latest_;
  bool stop_ = false;
  DisplaySurface surface_;  // the worker's: its refiner survives between shapes of one topology
  std::thread thread_;
};

}  // namespace plushie::gui
