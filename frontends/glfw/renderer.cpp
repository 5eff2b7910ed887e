#define GL_GLEXT_PROTOTYPES 1
#include "frontends/glfw/renderer.hpp"

#include <GL/glcorearb.h>

#include <cstdint>

namespace plushie::gui {

namespace {

const char* kSurfaceVS = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 nrm;
layout(location = 2) in vec2 uv_in;
uniform mat4 clip;
uniform mat3 view_t;
out vec3 n_view;
out vec2 uv;
void main() {
  gl_Position = clip * vec4(pos, 1.0);
  n_view = view_t * nrm;
  uv = uv_in;
})";

const char* kSurfaceFS = R"(#version 330 core
in vec3 n_view;
in vec2 uv;
uniform samplerBuffer face_rgb;
uniform int level;
uniform int face_base;  // the first refined face of this draw call (gl_PrimitiveID restarts per call)
uniform int textured;
uniform sampler2D image;
uniform vec4 uv_box;    // (u min, v min, 1 / width, 1 / height): the image fills the piece's box
out vec4 color;
void main() {
  vec3 base = texelFetch(face_rgb, (face_base + gl_PrimitiveID) >> (2 * level)).rgb;
  if (textured != 0) base = texture(image, vec2((uv.x - uv_box.x) * uv_box.z, 1.0 - (uv.y - uv_box.y) * uv_box.w)).rgb;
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
  GLuint bufs[] = {pos_vbo_, nrm_vbo_, uv_vbo_, ebo_, color_tbo_, line_vbo_};
  glDeleteBuffers(6, bufs);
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
  glGenBuffers(1, &uv_vbo_);
  glGenBuffers(1, &ebo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, pos_vbo_);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, nrm_vbo_);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(1);
  glBindBuffer(GL_ARRAY_BUFFER, uv_vbo_);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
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

void Renderer::draw_surface(const SurfaceArrays& s, const Eigen::Matrix4f& clip, const Eigen::Matrix3f& view_t,
                            bool upload, const std::vector<TexturedRange>& textured) {
  const std::vector<float>& face_rgb = s.face_rgb;
  if (s.triangles.empty() || face_rgb.empty()) return;
  glBindVertexArray(vao_);
  if (upload) {
    glBindBuffer(GL_ARRAY_BUFFER, pos_vbo_);
    glBufferData(GL_ARRAY_BUFFER, s.positions.size() * sizeof(float), s.positions.data(), GL_STREAM_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, nrm_vbo_);
    glBufferData(GL_ARRAY_BUFFER, s.normals.size() * sizeof(float), s.normals.data(), GL_STREAM_DRAW);
    if (!s.uvs.empty()) {
      glBindBuffer(GL_ARRAY_BUFFER, uv_vbo_);
      glBufferData(GL_ARRAY_BUFFER, s.uvs.size() * sizeof(float), s.uvs.data(), GL_STREAM_DRAW);
      glEnableVertexAttribArray(2);
    } else {
      glDisableVertexAttribArray(2);
    }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, s.triangles.size() * sizeof(uint32_t), s.triangles.data(), GL_STREAM_DRAW);
    glBindBuffer(GL_TEXTURE_BUFFER, color_tbo_);
    glBufferData(GL_TEXTURE_BUFFER, face_rgb.size() * sizeof(float), face_rgb.data(), GL_STREAM_DRAW);
  }
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_BUFFER, color_tex_);
  glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, color_tbo_);
  glUseProgram(surface_program_);
  glUniformMatrix4fv(glGetUniformLocation(surface_program_, "clip"), 1, GL_FALSE, clip.data());
  glUniformMatrix3fv(glGetUniformLocation(surface_program_, "view_t"), 1, GL_FALSE, view_t.data());
  glUniform1i(glGetUniformLocation(surface_program_, "face_rgb"), 0);
  glUniform1i(glGetUniformLocation(surface_program_, "image"), 1);
  glUniform1i(glGetUniformLocation(surface_program_, "level"), s.level);
  glEnable(GL_DEPTH_TEST);
  const GLint base = glGetUniformLocation(surface_program_, "face_base");
  const GLint tex_on = glGetUniformLocation(surface_program_, "textured");
  const GLint box = glGetUniformLocation(surface_program_, "uv_box");
  // Coloured faces in one call, or in the gaps between textured ranges (sorted by first face).
  const uint32_t faces = static_cast<uint32_t>(s.triangles.size() / 3);
  auto draw = [&](uint32_t first, uint32_t count) {
    if (count == 0) return;
    glUniform1i(base, static_cast<GLint>(first));
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * count), GL_UNSIGNED_INT,
                   reinterpret_cast<const void*>(static_cast<uintptr_t>(first) * 3 * sizeof(uint32_t)));
  };
  uint32_t next = 0;
  for (const TexturedRange& r : textured) {
    if (s.uvs.empty() || r.first_face < next || r.first_face + r.face_count > faces) continue;
    glUniform1i(tex_on, 0);
    draw(next, r.first_face - next);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, r.texture);
    glUniform1i(tex_on, 1);
    glUniform4f(box, r.uv_min[0], r.uv_min[1], 1.0f / r.uv_size[0], 1.0f / r.uv_size[1]);
    draw(r.first_face, r.face_count);
    next = r.first_face + r.face_count;
  }
  glUniform1i(tex_on, 0);
  draw(next, faces - next);
  glBindVertexArray(0);
}

unsigned Renderer::make_texture(const unsigned char* rgba, int width, int height) {
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

void Renderer::delete_texture(unsigned texture) {
  GLuint t = texture;
  if (t) glDeleteTextures(1, &t);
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
