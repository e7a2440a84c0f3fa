#include "renderer.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "gl.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb/stb_easy_font.h>
#pragma GCC diagnostic pop

namespace d2m::viewer {
namespace {

const char* kLitVs = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 nrm;
uniform mat4 model, vp;
out vec3 n_world; out vec3 p_world; out vec2 uv;
void main() {
  vec4 w = model * vec4(pos, 1.0);
  p_world = w.xyz;
  n_world = mat3(model) * nrm;
  uv = pos.xz;
  gl_Position = vp * w;
})";

// Ambient, a sky term, one key light, and a rim term that brightens surfaces seen edge-on (zero in the
// studio look).
const char* kLitFs = R"(#version 330 core
in vec3 n_world; in vec3 p_world; in vec2 uv;
uniform vec4 color;
uniform vec3 eye, key_dir, key_col, rim_col;
uniform float ambient, sky_k;
out vec4 frag;
void main() {
  vec3 n = normalize(n_world);
  float key = max(dot(n, normalize(key_dir)), 0.0);
  float sky = 0.5 + 0.5 * n.y;
  float rim = pow(1.0 - max(dot(n, normalize(eye - p_world)), 0.0), 3.0);
  frag = vec4(color.rgb * (ambient + sky_k * sky + key * key_col) + rim * rim_col, color.a);
})";

const char* kFloorFs = R"(#version 330 core
in vec3 n_world; in vec3 p_world; in vec2 uv;
uniform vec4 color; uniform float cell; uniform vec3 center;
out vec4 frag;
void main() {
  vec2 g = abs(fract(p_world.xz / cell - 0.5) - 0.5) / fwidth(p_world.xz / cell);
  float line = 1.0 - min(min(g.x, g.y), 1.0);
  float fade = clamp(1.0 - length(p_world.xz - center.xz) / (cell * 12.0), 0.0, 1.0);
  frag = vec4(mix(color.rgb, vec3(0.55, 0.58, 0.65), line * fade), 1.0);
})";

// The stage floor: a pool of light around the dancer that fades into the background colour.
const char* kPoolFs = R"(#version 330 core
in vec3 n_world; in vec3 p_world; in vec2 uv;
uniform vec4 color; uniform vec3 center; uniform float radius; uniform vec3 bg;
out vec4 frag;
void main() {
  float pool = 1.0 - smoothstep(0.0, 1.0, length(p_world.xz - center.xz) / radius);
  frag = vec4(mix(bg, color.rgb, pool), 1.0);
})";

const char* kShadowFs = R"(#version 330 core
in vec3 n_world; in vec3 p_world; in vec2 uv;
uniform vec4 color;
out vec4 frag;
void main() {
  float r2 = dot(uv, uv) * 4.0;  // the quad spans -0.5..0.5
  frag = vec4(0.0, 0.0, 0.0, color.a * clamp(1.0 - r2, 0.0, 1.0) * clamp(1.0 - r2, 0.0, 1.0));
})";

const char* kFlatVs = R"(#version 330 core
layout(location = 0) in vec2 pos;
uniform vec2 screen;
void main() { gl_Position = vec4(pos.x / screen.x * 2.0 - 1.0, 1.0 - pos.y / screen.y * 2.0, 0.0, 1.0); })";

const char* kFlatFs = R"(#version 330 core
uniform vec4 color;
out vec4 frag;
void main() { frag = color; })";

unsigned compile(unsigned type, const char* src) {
  const unsigned s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  int ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader: ") + log);
  }
  return s;
}

unsigned program(const char* vs, const char* fs) {
  const unsigned p = glCreateProgram();
  const unsigned a = compile(GL_VERTEX_SHADER, vs), b = compile(GL_FRAGMENT_SHADER, fs);
  glAttachShader(p, a);
  glAttachShader(p, b);
  glLinkProgram(p);
  glDeleteShader(a);
  glDeleteShader(b);
  int ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("shader program did not link");
  return p;
}

void push(std::vector<float>& v, const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
  v.insert(v.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z()});
}

// A cylinder of radius 1 from y = 0 to y = 1.
std::vector<float> cylinder_mesh(int seg) {
  std::vector<float> v;
  for (int i = 0; i < seg; ++i) {
    const float a0 = 2 * std::numbers::pi_v<float> * i / seg, a1 = 2 * std::numbers::pi_v<float> * (i + 1) / seg;
    const Eigen::Vector3f n0(std::cos(a0), 0, std::sin(a0)), n1(std::cos(a1), 0, std::sin(a1));
    const Eigen::Vector3f up(0, 1, 0);
    push(v, n0, n0), push(v, n1, n1), push(v, n1 + up, n1);
    push(v, n0, n0), push(v, n1 + up, n1), push(v, n0 + up, n0);
  }
  return v;
}

std::vector<float> sphere_mesh(int rings, int seg) {
  std::vector<float> v;
  auto at = [&](int r, int s) {
    const float th = std::numbers::pi_v<float> * r / rings, ph = 2 * std::numbers::pi_v<float> * s / seg;
    return Eigen::Vector3f(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
  };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < seg; ++s) {
      const auto a = at(r, s), b = at(r + 1, s), c = at(r + 1, s + 1), d = at(r, s + 1);
      push(v, a, a), push(v, b, b), push(v, c, c);
      push(v, a, a), push(v, c, c), push(v, d, d);
    }
  return v;
}

std::vector<float> quad_mesh() {
  std::vector<float> v;
  const Eigen::Vector3f n(0, 1, 0);
  push(v, {-0.5f, 0, -0.5f}, n), push(v, {0.5f, 0, 0.5f}, n), push(v, {0.5f, 0, -0.5f}, n);
  push(v, {-0.5f, 0, -0.5f}, n), push(v, {-0.5f, 0, 0.5f}, n), push(v, {0.5f, 0, 0.5f}, n);
  return v;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

Renderer::Renderer(const Skeleton& s) : skeleton_(s) {
  height_ = std::max(1e-6, s.rest_height());
  for (size_t j = 0; j < s.joints.size() && head_ < 0; ++j)
    if (lower(s.joints[j].name).find("head") != std::string::npos) head_ = static_cast<int>(j);
  lit_ = program(kLitVs, kLitFs);
  floor_ = program(kLitVs, kFloorFs);
  pool_ = program(kLitVs, kPoolFs);
  shadow_ = program(kLitVs, kShadowFs);
  flat_ = program(kFlatVs, kFlatFs);
  cylinder_ = upload(cylinder_mesh(18));
  sphere_ = upload(sphere_mesh(10, 18));
  quad_ = upload(quad_mesh());
  glGenVertexArrays(1, &hud_vao_);
  glGenBuffers(1, &hud_vbo_);
  Pose rest;
  rest.resize(s.joints.size());
  for (size_t j = 0; j < s.joints.size(); ++j) rest.translation[j] = s.joints[j].offset;
  set_pose(rest);
  have_floor_ = false;  // the rest pose says nothing about where the floor is
  // Body height: the rest pose's vertical extent (the root-to-farthest-joint size is only about half a body).
  double lo = 1e300, hi = -1e300;
  for (size_t j = 0; j < joints_.size(); ++j) {
    lo = std::min(lo, joints_[j].y()), hi = std::max(hi, joints_[j].y());
    if (s.joints[j].has_end_site) lo = std::min(lo, ends_[j].y()), hi = std::max(hi, ends_[j].y());
  }
  height_ = std::max(height_, hi - lo);
}

Renderer::~Renderer() {
  for (Mesh* m : {&cylinder_, &sphere_, &quad_}) glDeleteVertexArrays(1, &m->vao), glDeleteBuffers(1, &m->vbo);
  glDeleteVertexArrays(1, &hud_vao_);
  glDeleteBuffers(1, &hud_vbo_);
  for (unsigned p : {lit_, floor_, pool_, shadow_, flat_}) glDeleteProgram(p);
}

Renderer::Mesh Renderer::upload(const std::vector<float>& v) {
  Mesh m;
  glGenVertexArrays(1, &m.vao);
  glGenBuffers(1, &m.vbo);
  glBindVertexArray(m.vao);
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<long>(v.size() * sizeof(float)), v.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  m.count = static_cast<int>(v.size() / 6);
  return m;
}

void Renderer::set_pose(const Pose& pose) {
  forward_kinematics(skeleton_, pose, joints_, rotations_);
  ends_.assign(joints_.size(), Eigen::Vector3d::Zero());
  double low = 1e300;
  for (size_t j = 0; j < joints_.size(); ++j) {
    if (skeleton_.joints[j].has_end_site) ends_[j] = joints_[j] + rotations_[j] * skeleton_.joints[j].end_site;
    low = std::min(low, joints_[j].y());
    if (skeleton_.joints[j].has_end_site) low = std::min(low, ends_[j].y());
  }
  if (floor_fixed_) return;
  if (!have_floor_) floor_y_ = low, have_floor_ = true;
  else if (low < floor_y_) floor_y_ = low;
  else floor_y_ += 0.002 * (low - floor_y_);
}

void Renderer::draw_mesh(const Mesh& m, const Eigen::Matrix4f& model, const Eigen::Matrix4f& vp, const Eigen::Vector4f& color) {
  unsigned p = 0;
  glGetIntegerv(GL_CURRENT_PROGRAM, reinterpret_cast<int*>(&p));
  glUniformMatrix4fv(glGetUniformLocation(p, "model"), 1, GL_FALSE, model.data());
  glUniformMatrix4fv(glGetUniformLocation(p, "vp"), 1, GL_FALSE, vp.data());
  glUniform4fv(glGetUniformLocation(p, "color"), 1, color.data());
  glBindVertexArray(m.vao);
  glDrawArrays(GL_TRIANGLES, 0, m.count);
}

void Renderer::draw(int w, int h, const OrbitCamera& cam, const HudInfo* hud, const std::array<float, 4>& bg, bool floor) {
  glViewport(0, 0, w, h);
  glClearColor(bg[0], bg[1], bg[2], bg[3]);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  const double hgt = height_;
  const Eigen::Matrix4f vp = OrbitCamera::perspective(0.7, static_cast<double>(w) / std::max(1, h), 0.02 * hgt, 60 * hgt) * cam.view(hgt);
  if (floor) draw_floor(vp, cam, bg);
  draw_shadows(vp);
  set_lights(cam);
  // Bones as capsules: a cylinder between joints, spheres at the joints.
  glUseProgram(lit_);
  const float r = static_cast<float>(0.012 * hgt);
  const Eigen::Vector4f body(0.93f, 0.55f, 0.25f, 1.0f), joint(0.95f, 0.85f, 0.7f, 1.0f);
  auto bone = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, float radius) {
    const Eigen::Vector3d d = b - a;
    const double len = d.norm();
    if (len < 1e-9) return;
    const Eigen::Quaternionf q = Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitY(), (d / len).cast<float>());
    Eigen::Affine3f m = Eigen::Affine3f::Identity();
    m.translate(a.cast<float>());
    m.rotate(q);
    m.scale(Eigen::Vector3f(radius, static_cast<float>(len), radius));
    draw_mesh(cylinder_, m.matrix(), vp, body);
  };
  auto ball = [&](const Eigen::Vector3d& c, float radius, const Eigen::Vector4f& col) {
    Eigen::Affine3f m = Eigen::Affine3f::Identity();
    m.translate(c.cast<float>());
    m.scale(radius);
    draw_mesh(sphere_, m.matrix(), vp, col);
  };
  for (size_t j = 0; j < joints_.size(); ++j) {
    const int p = skeleton_.joints[j].parent;
    if (p >= 0) bone(joints_[static_cast<size_t>(p)], joints_[j], r);
    if (skeleton_.joints[j].has_end_site && static_cast<int>(j) != head_) bone(joints_[j], ends_[j], r * 0.8f);
    ball(joints_[j], r * 1.25f, joint);
  }
  // The head: on the head joint (halfway to its end site if it has one), or on the highest end site.
  Eigen::Vector3d hc;
  if (head_ >= 0) {
    const auto hj = static_cast<size_t>(head_);
    hc = skeleton_.joints[hj].has_end_site ? 0.5 * (joints_[hj] + ends_[hj]) : joints_[hj];
  } else {
    size_t top = 0;
    for (size_t j = 0; j < joints_.size(); ++j)
      if (joints_[j].y() > joints_[top].y()) top = j;
    hc = joints_[top];
  }
  ball(hc, static_cast<float>(0.055 * hgt), {0.98f, 0.8f, 0.6f, 1.0f});
  glDisable(GL_DEPTH_TEST);
  if (hud) draw_hud(w, h, *hud);
}

void Renderer::draw_floor(const Eigen::Matrix4f& vp, const OrbitCamera& cam, const std::array<float, 4>& bg) {
  const double hgt = height_;
  const Eigen::Vector3f center = cam.target.cast<float>();
  Eigen::Affine3f fm = Eigen::Affine3f::Identity();
  fm.translate(Eigen::Vector3f(center.x(), static_cast<float>(floor_y_), center.z()));
  fm.scale(static_cast<float>(40 * hgt));
  if (look_ == Look::Stage) {
    glUseProgram(pool_);
    const Eigen::Vector3f root = joints_[0].cast<float>();  // a follow spot: the pool stays on the dancer
    glUniform3fv(glGetUniformLocation(pool_, "center"), 1, root.data());
    glUniform1f(glGetUniformLocation(pool_, "radius"), static_cast<float>(1.3 * hgt));
    glUniform3f(glGetUniformLocation(pool_, "bg"), bg[0], bg[1], bg[2]);
    draw_mesh(quad_, fm.matrix(), vp, {0.24f, 0.22f, 0.21f, 1.0f});
    return;
  }
  // A grid of cells of 0.3 body heights.
  glUseProgram(floor_);
  glUniform1f(glGetUniformLocation(floor_, "cell"), static_cast<float>(0.3 * hgt));
  glUniform3fv(glGetUniformLocation(floor_, "center"), 1, center.data());
  draw_mesh(quad_, fm.matrix(), vp, {0.16f, 0.17f, 0.21f, 1.0f});
}

// A soft blob under the root; on the stage also a small, darker one under every joint near the floor,
// fading as it rises, so that a planted foot reads as standing on the floor.
void Renderer::draw_shadows(const Eigen::Matrix4f& vp) {
  const double hgt = height_;
  glEnable(GL_BLEND);
  // Colour blends over what is there; alpha accumulates, so over a transparent background the shadow
  // stays as partial alpha for the compositor.
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);
  glUseProgram(shadow_);
  auto blob = [&](const Eigen::Vector3d& at, double radius, float alpha) {
    Eigen::Affine3f m = Eigen::Affine3f::Identity();
    m.translate(Eigen::Vector3f(static_cast<float>(at.x()), static_cast<float>(floor_y_ + 0.002 * hgt), static_cast<float>(at.z())));
    m.scale(Eigen::Vector3f(static_cast<float>(radius), 1.0f, static_cast<float>(radius)));
    draw_mesh(quad_, m.matrix(), vp, {0, 0, 0, alpha});
  };
  const bool stage = look_ == Look::Stage;
  blob(joints_[0], 0.45 * hgt, stage ? 0.35f : 0.55f);
  if (stage) {
    const double reach = 0.1 * hgt;  // how high above the floor a joint still casts a contact shadow
    auto contact = [&](const Eigen::Vector3d& p) {
      const double above = p.y() - floor_y_;
      if (above < reach) blob(p, 0.16 * hgt, static_cast<float>(0.75 * std::pow(1.0 - std::max(0.0, above) / reach, 2.0)));
    };
    for (size_t j = 0; j < joints_.size(); ++j) {
      contact(joints_[j]);
      if (skeleton_.joints[j].has_end_site) contact(ends_[j]);
    }
  }
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
}

void Renderer::set_lights(const OrbitCamera& cam) {
  glUseProgram(lit_);
  const Eigen::Vector3f eye = cam.eye(height_).cast<float>();
  glUniform3fv(glGetUniformLocation(lit_, "eye"), 1, eye.data());
  if (look_ == Look::Stage) {
    glUniform3f(glGetUniformLocation(lit_, "key_dir"), -0.5f, 1.0f, 0.8f);
    glUniform3f(glGetUniformLocation(lit_, "key_col"), 1.0f, 0.9f, 0.78f);
    glUniform3f(glGetUniformLocation(lit_, "rim_col"), 0.35f, 0.55f, 1.0f);
    glUniform1f(glGetUniformLocation(lit_, "ambient"), 0.06f);
    glUniform1f(glGetUniformLocation(lit_, "sky_k"), 0.08f);
  } else {
    glUniform3f(glGetUniformLocation(lit_, "key_dir"), 0.4f, 1.0f, 0.7f);
    glUniform3f(glGetUniformLocation(lit_, "key_col"), 0.65f, 0.65f, 0.65f);
    glUniform3f(glGetUniformLocation(lit_, "rim_col"), 0.0f, 0.0f, 0.0f);
    glUniform1f(glGetUniformLocation(lit_, "ambient"), 0.25f);
    glUniform1f(glGetUniformLocation(lit_, "sky_k"), 0.2f);
  }
}

void Renderer::draw_hud(int w, int h, const HudInfo& hud) {
  glUseProgram(flat_);
  const float k = std::max(1.0f, static_cast<float>(h) / 360.0f);  // text scale: 2x at 720 lines, 1x at 360
  glUniform2f(glGetUniformLocation(flat_, "screen"), static_cast<float>(w) / k, static_cast<float>(h) / k);
  glBindVertexArray(hud_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, hud_vbo_);
  glEnableVertexAttribArray(0);
  // stb_easy_font draws at 1 unit per pixel; the shader's screen is scaled by k, and so is the text.
  auto text = [&](float x, float y, const std::string& s, const Eigen::Vector4f& col) {
    static char buf[200000];
    const int quads = stb_easy_font_print(x, y, const_cast<char*>(s.c_str()), nullptr, buf, sizeof buf);
    std::vector<float> tri;
    tri.reserve(static_cast<size_t>(quads) * 12);
    for (int q = 0; q < quads; ++q) {
      const float* v = reinterpret_cast<const float*>(buf + q * 64);
      const int order[6] = {0, 1, 2, 0, 2, 3};
      for (int corner : order) tri.push_back(v[corner * 4]), tri.push_back(v[corner * 4 + 1]);
    }
    glBufferData(GL_ARRAY_BUFFER, static_cast<long>(tri.size() * sizeof(float)), tri.data(), GL_STREAM_DRAW);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
    glUniform4fv(glGetUniformLocation(flat_, "color"), 1, col.data());
    glDrawArrays(GL_TRIANGLES, 0, static_cast<int>(tri.size() / 2));
  };
  auto rect = [&](float x, float y, float rw, float rh, const Eigen::Vector4f& col) {
    const float v[12] = {x, y, x + rw, y, x + rw, y + rh, x, y, x + rw, y + rh, x, y + rh};
    glBufferData(GL_ARRAY_BUFFER, sizeof v, v, GL_STREAM_DRAW);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
    glUniform4fv(glGetUniformLocation(flat_, "color"), 1, col.data());
    glDrawArrays(GL_TRIANGLES, 0, 6);
  };
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  const float rows = 62.0f + (hud.input_shown ? 12.0f : 0.0f) + (hud.beat_source.empty() ? 0.0f : 12.0f);
  // Wide enough for the longest line (the beat source's can be longer).
  rect(4, 4, hud.beat_source.empty() ? 176.0f : std::max(176.0f, 8.0f + 6.5f * static_cast<float>(hud.beat_source.size())), rows, {0, 0, 0, 0.45f});
  const Eigen::Vector4f white(0.92f, 0.94f, 0.97f, 1.0f), dim(0.6f, 0.65f, 0.7f, 1.0f);
  char line[160];
  text(8, 8, hud.title, white);
  std::snprintf(line, sizeof line, "%s %6.2f s%s", hud.locked ? "LOCKED" : "free", hud.time_s, hud.paused ? "  PAUSED" : "");
  text(8, 20, line, hud.locked ? white : dim);
  if (hud.bpm > 0 || hud.segment != ' ') {
    std::snprintf(line, sizeof line, "%5.1f bpm   section %c", hud.bpm, hud.segment);
    text(8, 32, line, white);
  }
  std::string extra;
  if (hud.lookahead_s >= 0) std::snprintf(line, sizeof line, "ahead %.2f s ", hud.lookahead_s), extra += line;
  if (hud.latency_ms >= 0) std::snprintf(line, sizeof line, "lat %.0f ms ", hud.latency_ms), extra += line;
  if (hud.xruns >= 0) std::snprintf(line, sizeof line, "xruns %lld", hud.xruns), extra += line;
  text(8, 44, extra, dim);
  if (hud.input_shown) {
    std::snprintf(line, sizeof line, "in %.0f dBFS%s", hud.input_dbfs, hud.input_quiet ? "  QUIET" : "");
    text(8, 56, line, hud.input_quiet ? Eigen::Vector4f(1.0f, 0.55f, 0.3f, 1.0f) : dim);
  }
  if (!hud.beat_source.empty()) text(8, hud.input_shown ? 68 : 56, hud.beat_source, dim);
  // The beat flash: a square that lights on each beat.
  const float a = static_cast<float>(std::clamp(hud.beat_flash, 0.0, 1.0));
  rect(130, 10, 18, 18, {1.0f, 0.45f + 0.4f * a, 0.2f, 0.15f + 0.85f * a});
  glDisable(GL_BLEND);
}

}  // namespace d2m::viewer
