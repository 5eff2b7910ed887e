#pragma once
// A view of the world: an orthographic camera orbiting the world origin. The front view looks along -z
// with +x right and +y up. yaw rotates about +y first, then pitch about the camera's x axis.
// View coordinates: (x right, y up, depth towards the viewer), in cm.
#include <Eigen/Core>

namespace plushie {

struct View {
  double yaw_deg = 0.0;
  double pitch_deg = 0.0;

  // Columns are the camera's right, up and back (towards the viewer) axes in world coordinates.
  Eigen::Matrix3d basis() const;
  Eigen::Vector3d to_world(double x, double y, double depth = 0.0) const;
  Eigen::Vector3d to_view(const Eigen::Vector3d& world) const;  // (x, y, depth)
};

}  // namespace plushie
