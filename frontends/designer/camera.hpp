#pragma once
// The 3D view's camera: the engine's orthographic View (yaw, pitch about the world origin) plus where the
// viewport looks in the view plane and its scale. Strokes drawn on screen become view-plane cm through
// to_view_plane, which is exactly what the operations' "stroke" and "view" fields mean in the design file.
#include <Eigen/Core>

#include "engine/core/model.hpp"
#include "engine/core/view.hpp"

namespace plushie::designer {

struct Viewport {
  int x = 0, y = 0, width = 1, height = 1;  // window pixels, origin top-left, y down
  bool contains(const Eigen::Vector2d& px) const {
    return px.x() >= x && px.x() < x + width && px.y() >= y && px.y() < y + height;
  }
};

struct Camera {
  View view;
  Eigen::Vector2d center{0.0, 0.0};  // view-plane cm at the viewport's centre
  double cm_per_px = 0.06;

  Eigen::Vector2d to_view_plane(const Eigen::Vector2d& px, const Viewport& vp) const;
  Eigen::Vector2d view_plane_to_screen(const Eigen::Vector2d& xy, const Viewport& vp) const;
  Eigen::Vector2d project(const Eigen::Vector3d& world, const Viewport& vp) const;  // to window pixels
  void orbit(double dx_px, double dy_px);  // 0.4 degree per pixel, pitch kept within +-89
  void pan(double dx_px, double dy_px);
  void zoom(double factor, const Eigen::Vector2d& about_px, const Viewport& vp);  // keeps about_px fixed
  void frame(const Model& model, const Viewport& vp);  // the whole model in view with a margin
  // Column-major 4x4 matrix from world cm to OpenGL clip space for this viewport.
  Eigen::Matrix4f clip_matrix(const Viewport& vp) const;
};

}  // namespace plushie::designer
