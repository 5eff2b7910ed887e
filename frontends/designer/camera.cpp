#include "frontends/designer/camera.hpp"

#include <algorithm>
#include <cmath>

namespace plushie::designer {

Eigen::Vector2d Camera::to_view_plane(const Eigen::Vector2d& px, const Viewport& vp) const {
  const double sx = px.x() - (vp.x + 0.5 * vp.width), sy = px.y() - (vp.y + 0.5 * vp.height);
  return center + cm_per_px * Eigen::Vector2d(sx, -sy);
}

Eigen::Vector2d Camera::view_plane_to_screen(const Eigen::Vector2d& xy, const Viewport& vp) const {
  const Eigen::Vector2d d = (xy - center) / cm_per_px;
  return {vp.x + 0.5 * vp.width + d.x(), vp.y + 0.5 * vp.height - d.y()};
}

Eigen::Vector2d Camera::project(const Eigen::Vector3d& world, const Viewport& vp) const {
  const Eigen::Vector3d v = view.to_view(world);
  return view_plane_to_screen(v.head<2>(), vp);
}

void Camera::orbit(double dx_px, double dy_px) {
  view.yaw_deg = std::remainder(view.yaw_deg + 0.4 * dx_px, 360.0);
  view.pitch_deg = std::clamp(view.pitch_deg + 0.4 * dy_px, -89.0, 89.0);
}

void Camera::pan(double dx_px, double dy_px) { center -= cm_per_px * Eigen::Vector2d(dx_px, -dy_px); }

void Camera::zoom(double factor, const Eigen::Vector2d& about_px, const Viewport& vp) {
  const Eigen::Vector2d before = to_view_plane(about_px, vp);
  cm_per_px = std::clamp(cm_per_px / factor, 1e-4, 10.0);
  center += before - to_view_plane(about_px, vp);
}

void Camera::frame(const Model& model, const Viewport& vp) {
  if (model.mesh.num_vertices() == 0) return;
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (int32_t v = 0; v < model.mesh.num_vertices(); ++v) {
    const Eigen::Vector2d p = view.to_view(model.world(v)).head<2>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  center = 0.5 * (lo + hi);
  const Eigen::Vector2d extent = (hi - lo).cwiseMax(1e-3);
  cm_per_px = 1.25 * std::max(extent.x() / vp.width, extent.y() / vp.height);
}

Eigen::Matrix4f Camera::clip_matrix(const Viewport& vp) const {
  // clip = S (B^T world - (center, 0)); depth points towards the viewer, OpenGL's z away from it.
  const Eigen::Matrix3d bt = view.basis().transpose();
  const double sx = 2.0 / (cm_per_px * vp.width), sy = 2.0 / (cm_per_px * vp.height), sz = 1.0 / 1000.0;
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.block<1, 3>(0, 0) = sx * bt.row(0);
  m.block<1, 3>(1, 0) = sy * bt.row(1);
  m.block<1, 3>(2, 0) = -sz * bt.row(2);
  m(0, 3) = -sx * center.x();
  m(1, 3) = -sy * center.y();
  m(3, 3) = 1.0;
  return m.cast<float>();
}

}  // namespace plushie::designer
