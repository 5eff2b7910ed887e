#pragma once
// OpenGL 3.3 core drawing of the 3D view: the smooth display surface, coloured per patch (a buffer
// texture indexed by the original face, gl_PrimitiveID >> 2 x level), and seam lines on top of it.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "frontends/glfw/subdivision.hpp"

namespace plushie::gui {

// A range of refined faces (one patch) drawn with a texture image fitted to its (u, v) box.
struct TexturedRange {
  uint32_t first_face = 0, face_count = 0;
  unsigned texture = 0;
  float uv_min[2] = {0, 0}, uv_size[2] = {1, 1};
};

class Renderer {
 public:
  ~Renderer();
  bool init(std::string& error);
  // upload: the surface or the colours changed since the last call (else the buffers are reused).
  // textured: patches drawn with an image instead of their colour (needs the surface's uvs).
  void draw_surface(const SurfaceArrays& surface, const Eigen::Matrix4f& clip, const Eigen::Matrix3f& view_basis_t,
                    bool upload = true, const std::vector<TexturedRange>& textured = {});
  // An RGBA image as a mipmapped texture; 0 on failure.
  unsigned make_texture(const unsigned char* rgba, int width, int height);
  void delete_texture(unsigned texture);
  // Pairs of points (GL_LINES), world cm.
  void draw_lines(const std::vector<float>& xyz, const Eigen::Vector3f& rgb, const Eigen::Matrix4f& clip);

 private:
  unsigned surface_program_ = 0, line_program_ = 0;
  unsigned vao_ = 0, pos_vbo_ = 0, nrm_vbo_ = 0, uv_vbo_ = 0, ebo_ = 0, color_tbo_ = 0, color_tex_ = 0;
  unsigned line_vao_ = 0, line_vbo_ = 0;
};

}  // namespace plushie::gui
