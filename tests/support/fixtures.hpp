#pragma once
// Shared test fixtures: circle strokes, a pillow model and its measures, temporary folders, file reading.
// Engine tests build their meshes here, without any operation (the transactions test, which runs the
// registered operations, makes its model with create).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "engine/core/model.hpp"
#include "engine/geom/polyline.hpp"
#include "engine/sim/admm_solver.hpp"
#include "engine/surgery/two_sided.hpp"

namespace plushie::test {

inline Polyline2 circle(double r, int n, Eigen::Vector2d c = {0, 0}) {
  Polyline2 p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    p.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
  }
  return p;
}

// A flat two-disc pillow of cut radius `radius` (the engine's two-sided pattern, no operation).
inline Model pillow(double radius, double edge_length) { return flat_pillow(circle(radius, 64), edge_length); }

// The same pillow stuffed by ADMM from flat (no operation); empty positions if it did not converge.
inline Model stuffed_pillow(double radius, double edge_length) {
  Model m = pillow(radius, edge_length);
  AdmmSolver s;
  s.reset(m.mesh);
  if (!s.run(m.mesh, 100000).converged) m.mesh.x.clear();
  return m;
}

// Largest distance from the axis, full height and enclosed volume of a pillow made in the xy-plane, and
// how far its seam is from a circle: (largest - smallest distance of a seam vertex from the axis) / mean.
struct PillowShape {
  double radius, thickness, volume, rim_spread;
};
inline PillowShape measure_pillow(const SimMesh& m) {
  double r = 0, zmin = 1e30, zmax = -1e30;
  for (int v = 0; v < m.num_vertices(); ++v) {
    r = std::max(r, std::hypot(double(m.x[v]), double(m.y[v])));
    zmin = std::min(zmin, double(m.z[v]));
    zmax = std::max(zmax, double(m.z[v]));
  }
  double rim_min = 1e30, rim_max = 0, rim_sum = 0;
  int rim_count = 0;
  for (int e = 0; e < static_cast<int>(m.seam.size()); ++e) {
    if (!m.seam[e]) continue;
    for (int v : {m.edge_v0[e], m.edge_v1[e]}) {
      const double rv = std::hypot(double(m.x[v]), double(m.y[v]));
      rim_min = std::min(rim_min, rv);
      rim_max = std::max(rim_max, rv);
      rim_sum += rv;
      ++rim_count;
    }
  }
  const double spread = rim_count > 0 ? (rim_max - rim_min) / (rim_sum / rim_count) : 0.0;
  return {r, zmax - zmin, m.volume(), spread};
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::random_device rd;
    path = std::filesystem::temp_directory_path() / ("plushie-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

inline std::string source_path(const std::string& rel) { return std::string(PLUSHIE_SOURCE_DIR) + "/" + rel; }

}  // namespace plushie::test
