#include "engine/core/view.hpp"

#include <cmath>
#include <numbers>

namespace plushie {

Eigen::Matrix3d View::basis() const {
  const double yaw = yaw_deg * std::numbers::pi / 180.0;
  const double pitch = pitch_deg * std::numbers::pi / 180.0;
  // Orbit: rotate the front camera about world +y by yaw, then about its own x axis by pitch.
  Eigen::Matrix3d ry;
  ry << std::cos(yaw), 0, std::sin(yaw), 0, 1, 0, -std::sin(yaw), 0, std::cos(yaw);
  Eigen::Matrix3d rx;
  rx << 1, 0, 0, 0, std::cos(pitch), -std::sin(pitch), 0, std::sin(pitch), std::cos(pitch);
  return ry * rx;
}

Eigen::Vector3d View::to_world(double x, double y, double depth) const {
  return basis() * Eigen::Vector3d(x, y, depth);
}

Eigen::Vector3d View::to_view(const Eigen::Vector3d& world) const {
  return basis().transpose() * world;
}

}  // namespace plushie
