#define GL_GLEXT_PROTOTYPES 1
#include "frontends/glfw/renderer.hpp"

#include <GL/glcorearb.h>

namespace plushie::gui {

namespace {

const char* kSurfaceVS = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 nrm;
uniform mat4 clip;
uniform mat3 view_t;
out vec3 n_view;
void main() {
  gl_Position = clip * vec4(pos, 1.0);
  n_view = view_t * nrm;
})";

const char* kSurfaceFS = R"(#version 330 core
in vec3 n_view;
uniform samplerBuffer face_rgb;
uniform int level;
out vec4 color;
void main() {
  vec3 base = texelFetch(face_rgb, gl_PrimitiveID >> (2 * level)).rgb;
  vec3 n = normalize(n_view);
  float lambert = abs(dot(n, normalize(vec3(0.3, 0.5, 1.0))));
  float rim = pow(1.0 - abs(n.z), 3.0);
  color = vec4(base * (0.30 + 0.70 * lambert) + 0.12 * rim, 1.0);
})";

const char* kLineVS = R"(#version 330 core
layout(location = 0) in vec3 pos;
uniform mat4 clip;
void main() { gl_Position = clip * vec4(pos, 1.0); gl_Position.z -= 0.002 * gl_Position.w; })";

const char* kLineFS = R"(#version 330 core
uniform vec3 rgb;
out vec4 color;
void main() { color = vec4(rgb, 1.0); })";

unsigned compile(const char* vs, const char* fs, std::string& error) {
  auto stage = [&](GLenum type, const char* src) -> GLuint {
    GLuint s = glCreateShader(type);
    glShaderSource(s, 1, &src, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[1024];
      glGetShaderInfoLog(s, sizeof log, nullptr, log);
      error = std::string("shader: ") + log;
    }
    return s;
  };
  GLuint v = stage(GL_VERTEX_SHADER, vs), f = stage(GL_FRAGMENT_SHADER, fs);
  GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok && error.empty()) error = "shader program did not link";
  return p;
}

}  // namespace

Renderer::~Renderer() {
  if (!surface_program_) return;
  glDeleteProgram(surface_program_);
  glDeleteProgram(line_program_);
  GLuint bufs[] = {pos_vbo_, nrm_vbo_, ebo_, color_tbo_, line_vbo_};
  glDeleteBuffers(5, bufs);
  glDeleteTextures(1, &color_tex_);
  GLuint vaos[] = {vao_, line_vao_};
  glDeleteVertexArrays(2, vaos);
}

bool Renderer::init(std::string& error) {
  surface_program_ = compile(kSurfaceVS, kSurfaceFS, error);
  line_program_ = compile(kLineVS, kLineFS, error);
  if (!error.empty()) return false;
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &pos_vbo_);
  glGenBuffers(1, &nrm_vbo_);
  glGenBuffers(1, &ebo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, pos_vbo_);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, nrm_vbo_);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(1);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  glBindVertexArray(0);
  glGenBuffers(1, &color_tbo_);
  glGenTextures(1, &color_tex_);
  glGenVertexArrays(1, &line_vao_);
  glGenBuffers(1, &line_vbo_);
  glBindVertexArray(line_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, line_vbo_);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glBindVertexArray(0);
  return true;
}

void Renderer::draw_surface(const DisplaySurface& s, const std::vector<float>& face_rgb, const Eigen::Matrix4f& clip,
                            const Eigen::Matrix3f& view_t, bool upload) {
  if (s.triangles().empty() || face_rgb.empty()) return;
  glBindVertexArray(vao_);
  if (upload) {
  glBindBuffer(GL_ARRAY_BUFFER, pos_vbo_);
  glBufferData(GL_ARRAY_BUFFER, s.positions().size() * sizeof(float), s.positions().data(), GL_STREAM_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, nrm_vbo_);
  glBufferData(GL_ARRAY_BUFFER, s.normals().size() * sizeof(float), s.normals().data(), GL_STREAM_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, s.triangles().size() * sizeof(uint32_t), s.triangles().data(), GL_STREAM_DRAW);
  glBindBuffer(GL_TEXTURE_BUFFER, color_tbo_);
  glBufferData(GL_TEXTURE_BUFFER, face_rgb.size() * sizeof(float), face_rgb.data(), GL_STREAM_DRAW);
  }
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_BUFFER, color_tex_);
  glTexBuffer(GL_TEXTURE_BUFFER, GL_RGB32F, color_tbo_);
  glUseProgram(surface_program_);
  glUniformMatrix4fv(glGetUniformLocation(surface_program_, "clip"), 1, GL_FALSE, clip.data());
  glUniformMatrix3fv(glGetUniformLocation(surface_program_, "view_t"), 1, GL_FALSE, view_t.data());
  glUniform1i(glGetUniformLocation(surface_program_, "face_rgb"), 0);
  glUniform1i(glGetUniformLocation(surface_program_, "level"), s.level());
  glEnable(GL_DEPTH_TEST);
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(s.triangles().size()), GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
}

void Renderer::draw_lines(const std::vector<float>& xyz, const Eigen::Vector3f& rgb, const Eigen::Matrix4f& clip) {
  if (xyz.empty()) return;
  glBindVertexArray(line_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, line_vbo_);
  glBufferData(GL_ARRAY_BUFFER, xyz.size() * sizeof(float), xyz.data(), GL_STREAM_DRAW);
  glUseProgram(line_program_);
  glUniformMatrix4fv(glGetUniformLocation(line_program_, "clip"), 1, GL_FALSE, clip.data());
  glUniform3fv(glGetUniformLocation(line_program_, "rgb"), 1, rgb.data());
  glEnable(GL_DEPTH_TEST);
  glDrawArrays(GL_LINES, 0, static_cast<GLsizei>(xyz.size() / 3));
  glBindVertexArray(0);
}

}  // namespace plushie::gui
