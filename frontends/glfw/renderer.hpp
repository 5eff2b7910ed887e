#pragma once
// OpenGL 3.3 core drawing of the 3D view: the smooth display surface, coloured per patch (a buffer
// texture indexed by the original face, gl_PrimitiveID >> 2 x level), and seam lines on top of it.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "frontends/glfw/subdivision.hpp"

namespace plushie::gui {

class Renderer {
 public:
  ~Renderer();
  bool init(std::string& error);
  // rgb per original face (3 floats each).
  // upload: the surface or the colours changed since the last call (else the buffers are reused).
  void draw_surface(const DisplaySurface& surface, const std::vector<float>& face_rgb, const Eigen::Matrix4f& clip,
                    const Eigen::Matrix3f& view_basis_t, bool upload = true);
  // Pairs of points (GL_LINES), world cm.
  void draw_lines(const std::vector<float>& xyz, const Eigen::Vector3f& rgb, const Eigen::Matrix4f& clip);

 private:
  unsigned surface_program_ = 0, line_program_ = 0;
  unsigned vao_ = 0, pos_vbo_ = 0, nrm_vbo_ = 0, ebo_ = 0, color_tbo_ = 0, color_tex_ = 0;
  unsigned line_vao_ = 0, line_vbo_ = 0;
};

}  // namespace plushie::gui
