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

// The character, skinned here: each vertex blends up to four skinning matrices, read from a texture
// buffer (four texels a matrix), so a rig of any size fits. `model` places the dancer.
const char* kSkinVs = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 nrm;
layout(location = 2) in vec2 texcoord;
layout(location = 3) in uvec4 joints;
layout(location = 4) in vec4 weights;
uniform mat4 model, vp;
uniform samplerBuffer bones;
uniform int bone_base;  // this dancer's first matrix: every dancer's are in the buffer at once
out vec3 n_world; out vec3 p_world; out vec2 uv;
mat4 bone(uint j) {
  int b = (bone_base + int(j)) * 4;
  return mat4(texelFetch(bones, b), texelFetch(bones, b + 1), texelFetch(bones, b + 2), texelFetch(bones, b + 3));
}
void main() {
  mat4 s = weights.x * bone(joints.x) + weights.y * bone(joints.y) + weights.z * bone(joints.z) + weights.w * bone(joints.w);
  vec4 w = model * (s * vec4(pos, 1.0));
  p_world = w.xyz;
  n_world = mat3(model) * (mat3(s) * nrm);
  uv = texcoord;
  gl_Position = vp * w;
})";

// The lit shader's light on a base colour (times the texture, if any). A soft wrap on the key keeps
// the shadowed side of a smooth body from going flat black; cut-out texels (hair cards) are dropped.
const char* kSkinFs = R"(#version 330 core
in vec3 n_world; in vec3 p_world; in vec2 uv;
uniform vec4 color;
uniform sampler2D tex;
uniform int textured;
uniform vec3 eye, key_dir, key_col, rim_col;
uniform float ambient, sky_k;
out vec4 frag;
void main() {
  vec4 base = color;
  if (textured != 0) base *= texture(tex, uv);
  if (base.a < 0.5) discard;
  vec3 n = normalize(n_world);
  vec3 v = normalize(eye - p_world);
  if (dot(n, v) < 0.0) n = -n;  // single-sided cloth seen from behind
  float key = max((dot(n, normalize(key_dir)) + 0.25) / 1.25, 0.0);
  float sky = 0.5 + 0.5 * n.y;
  float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0);
  frag = vec4(base.rgb * (ambient + sky_k * sky + key * key_col) + rim * rim_col, 1.0);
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

Renderer::Renderer(const Skeleton& s, const CharacterModel* character) : skeleton_(s) {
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
  if (character) {
    auto r = std::make_unique<HumanoidRetarget>(s, character->hip_height());
    if (r->missing_required().empty()) character_ = character, retarget_ = std::move(r);
  }
  if (character_) upload_character();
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
  if (character_) height_ = character_->height();
}

void Renderer::upload_character() {
  const CharacterModel& c = *character_;
  skin_ = program(kSkinVs, kSkinFs);
  glGenVertexArrays(1, &char_vao_);
  glBindVertexArray(char_vao_);
  glGenBuffers(1, &char_vbo_);
  glBindBuffer(GL_ARRAY_BUFFER, char_vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<long>(c.vertices.size() * sizeof(CharacterVertex)), c.vertices.data(), GL_STATIC_DRAW);
  const auto stride = static_cast<int>(sizeof(CharacterVertex));
  auto at = [](std::size_t off) { return reinterpret_cast<void*>(off); };
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, at(offsetof(CharacterVertex, pos)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, at(offsetof(CharacterVertex, nrm)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, at(offsetof(CharacterVertex, uv)));
  glEnableVertexAttribArray(3);
  glVertexAttribIPointer(3, 4, GL_UNSIGNED_SHORT, stride, at(offsetof(CharacterVertex, joints)));
  glEnableVertexAttribArray(4);
  glVertexAttribPointer(4, 4, GL_FLOAT, GL_FALSE, stride, at(offsetof(CharacterVertex, weights)));
  glGenBuffers(1, &char_ibo_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, char_ibo_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<long>(c.indices.size() * sizeof(std::uint32_t)), c.indices.data(), GL_STATIC_DRAW);
  glBindVertexArray(0);
  glGenBuffers(1, &bone_tbo_);
  glBindBuffer(GL_TEXTURE_BUFFER, bone_tbo_);
  glBufferData(GL_TEXTURE_BUFFER, static_cast<long>(c.slots() * 16 * sizeof(float)), nullptr, GL_STREAM_DRAW);
  glGenTextures(1, &bone_tex_);
  glBindTexture(GL_TEXTURE_BUFFER, bone_tex_);
  glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, bone_tbo_);
  for (const CharacterImage& im : c.images) {
    unsigned t = 0;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, im.width, im.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, im.rgba.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    images_.push_back(t);
  }
  glUseProgram(skin_);
  glUniform1i(glGetUniformLocation(skin_, "bones"), 0);
  glUniform1i(glGetUniformLocation(skin_, "tex"), 1);
}

Renderer::~Renderer() {
  for (Mesh* m : {&cylinder_, &sphere_, &quad_}) glDeleteVertexArrays(1, &m->vao), glDeleteBuffers(1, &m->vbo);
  glDeleteVertexArrays(1, &hud_vao_);
  glDeleteBuffers(1, &hud_vbo_);
  for (unsigned p : {lit_, floor_, pool_, shadow_, flat_}) glDeleteProgram(p);
  if (character_) {
    glDeleteProgram(skin_);
    glDeleteVertexArrays(1, &char_vao_);
    for (unsigned b : {char_vbo_, char_ibo_, bone_tbo_}) glDeleteBuffers(1, &b);
    glDeleteTextures(1, &bone_tex_);
    for (unsigned t : images_) glDeleteTextures(1, &t);
  }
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

namespace {

// The pose seen in a mirror across the body's middle plane (x = 0): left and right bones swap, and
// each rotation is reflected (its axis's x stays, y and z turn round).
void mirror(HumanoidPose& p) {
  auto reflect = [](const Eigen::Quaterniond& q) { return Eigen::Quaterniond(q.w(), q.x(), -q.y(), -q.z()); };
  for (int b = 0; b < kHumanBones; ++b) {
    const std::string name = human_bone_name(static_cast<HumanBone>(b));
    if (name.rfind("Left", 0) == 0) {
      const int other = human_bone_from_name(("Right" + name.substr(4)).c_str());
      const Eigen::Quaterniond l = p.local[static_cast<size_t>(b)];
      p.local[static_cast<size_t>(b)] = reflect(p.local[static_cast<size_t>(other)]);
      p.local[static_cast<size_t>(other)] = reflect(l);
    } else if (name.rfind("Right", 0) != 0) {
      p.local[static_cast<size_t>(b)] = reflect(p.local[static_cast<size_t>(b)]);
    }
  }
  p.hips.x() = -p.hips.x();
}

// Formation places in body heights: the lead in front, the others in a widening V behind.
Eigen::Vector3d place(int i) {
  if (i == 0) return Eigen::Vector3d::Zero();
  const int row = (i + 1) / 2;
  const double side = (i % 2 ? -1.0 : 1.0) * 0.75 * row;
  return {side, 0.0, -0.7 * row};
}

}  // namespace

void Renderer::set_pose(const Pose& pose) {
  forward_kinematics(skeleton_, pose, joints_, rotations_);
  ends_.assign(joints_.size(), Eigen::Vector3d::Zero());
  for (size_t j = 0; j < joints_.size(); ++j)
    if (skeleton_.joints[j].has_end_site) ends_[j] = joints_[j] + rotations_[j] * skeleton_.joints[j].end_site;
  if (character_) {
    retarget_->retarget(joints_, rotations_, hpose_);
    if (mirror_) mirror(hpose_);
    character_->pose(hpose_, cpose_);
  }
  if (floor_fixed_) return;
  const double low = lowest_point();
  if (!have_floor_) floor_y_ = low, have_floor_ = true;
  else if (low < floor_y_) floor_y_ = low;
  else floor_y_ += 0.002 * (low - floor_y_);
}

Eigen::Vector2d Renderer::project(const Eigen::Vector3d& p) const {
  const Eigen::Vector4f c = last_vp_ * Eigen::Vector4f(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), 1.0f);
  const double x = c.x() / c.w(), y = c.y() / c.w();
  return {(x * 0.5 + 0.5) * last_w_, (0.5 - y * 0.5) * last_h_};
}


void Renderer::set_poses(const std::vector<Pose>& poses, const std::vector<bool>& mirror_flags) {
  troupe_.clear();
  if (poses.empty()) return;
  if (character_) {
    for (size_t i = 1; i < poses.size(); ++i) {
      mirror_ = i < mirror_flags.size() && mirror_flags[i];
      set_pose(poses[i]);
      Figure f;
      f.offset = place(static_cast<int>(i)) * height_;
      f.pose = cpose_;
      Eigen::Matrix4f shift = Eigen::Matrix4f::Identity();
      shift.block<3, 1>(0, 3) = f.offset.cast<float>();
      for (auto& m : f.pose.skin) m = shift * m;
      for (auto& b : f.pose.bones) b += f.offset;
      for (auto& p : f.pose.samples) p += f.offset;
      troupe_.push_back(std::move(f));
    }
  }
  mirror_ = !mirror_flags.empty() && mirror_flags[0];
  set_pose(poses[0]);
  mirror_ = false;
}

Eigen::Vector3d Renderer::troupe_centre() const {
  Eigen::Vector3d c = root_position();
  for (const Figure& f : troupe_) c += f.pose.bones[0];
  return c / static_cast<double>(1 + troupe_.size());
}

double Renderer::troupe_extent() const {
  double e = 0;
  for (const Figure& f : troupe_) e = std::max(e, Eigen::Vector2d(f.offset.x(), f.offset.z()).norm());
  return e;
}

double Renderer::lowest_point() const {
  if (character_) return cpose_.lowest;
  double low = 1e300;
  for (size_t j = 0; j < joints_.size(); ++j) {
    low = std::min(low, joints_[j].y());
    if (skeleton_.joints[j].has_end_site) low = std::min(low, ends_[j].y());
  }
  return low;
}

void Renderer::fit_floor(const MotionClip& clip) {
  double low = 1e300;
  Pose p;
  const int step = std::max(1, clip.frames / 400);
  for (int f = 0; f < clip.frames; f += step) {
    channels_to_pose(clip.skeleton, clip.frame(f), p);
    set_pose(p);
    low = std::min(low, lowest_point());
  }
  if (low < 1e299) set_floor(low);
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
  last_vp_ = vp, last_w_ = w, last_h_ = h;
  if (floor) draw_floor(vp, cam, bg);
  draw_shadows(vp);
  if (character_) {
    set_lights(skin_, cam);
    // Every dancer's skinning matrices in one upload: refilling the buffer between draws would make
    // the driver finish each dancer before the next (Mesa's llvmpipe renders the frame again each time).
    skin_all_.assign(cpose_.skin.begin(), cpose_.skin.end());
    for (const Figure& f : troupe_) skin_all_.insert(skin_all_.end(), f.pose.skin.begin(), f.pose.skin.end());
    glBindBuffer(GL_TEXTURE_BUFFER, bone_tbo_);
    glBufferData(GL_TEXTURE_BUFFER, static_cast<long>(skin_all_.size() * 16 * sizeof(float)), skin_all_.data(), GL_STREAM_DRAW);
    for (size_t i = 0; i <= troupe_.size(); ++i) draw_character(vp, static_cast<int>(i * character_->slots()));
  } else {
    set_lights(lit_, cam);
    draw_sticks(vp);
  }
  glDisable(GL_DEPTH_TEST);
  if (hud) draw_hud(w, h, *hud);
}

void Renderer::draw_character(const Eigen::Matrix4f& vp, int bone_base) {
  glUseProgram(skin_);
  glUniform1i(glGetUniformLocation(skin_, "bone_base"), bone_base);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_BUFFER, bone_tex_);
  const Eigen::Matrix4f model = Eigen::Matrix4f::Identity();
  glUniformMatrix4fv(glGetUniformLocation(skin_, "model"), 1, GL_FALSE, model.data());
  glUniformMatrix4fv(glGetUniformLocation(skin_, "vp"), 1, GL_FALSE, vp.data());
  glBindVertexArray(char_vao_);
  for (const CharacterPart& part : character_->parts) {
    glUniform4fv(glGetUniformLocation(skin_, "color"), 1, part.color.data());
    glUniform1i(glGetUniformLocation(skin_, "textured"), part.image >= 0);
    if (part.image >= 0) {
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_2D, images_[static_cast<size_t>(part.image)]);
      glActiveTexture(GL_TEXTURE0);
    }
    glDrawElements(GL_TRIANGLES, static_cast<int>(part.count), GL_UNSIGNED_INT, reinterpret_cast<void*>(static_cast<std::size_t>(part.first) * 4));
  }
  glBindVertexArray(0);
}

void Renderer::draw_sticks(const Eigen::Matrix4f& vp) {
  const double hgt = height_;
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
}

void Renderer::draw_floor(const Eigen::Matrix4f& vp, const OrbitCamera& cam, const std::array<float, 4>& bg) {
  const double hgt = height_;
  const Eigen::Vector3f center = cam.target.cast<float>();
  Eigen::Affine3f fm = Eigen::Affine3f::Identity();
  fm.translate(Eigen::Vector3f(center.x(), static_cast<float>(floor_y_), center.z()));
  fm.scale(static_cast<float>(40 * hgt));
  if (look_ == Look::Stage) {
    glUseProgram(pool_);
    const Eigen::Vector3f root = troupe_centre().cast<float>();  // a follow spot: the pool stays on the dancers
    glUniform3fv(glGetUniformLocation(pool_, "center"), 1, root.data());
    glUniform1f(glGetUniformLocation(pool_, "radius"), static_cast<float>(1.3 * hgt + troupe_extent()));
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
  blob(root_position(), 0.45 * hgt, stage ? 0.35f : 0.55f);
  if (stage) {
    const double reach = 0.1 * hgt;  // how high above the floor a joint still casts a contact shadow
    auto contact = [&](const Eigen::Vector3d& p) {
      const double above = p.y() - floor_y_;
      if (above < reach) blob(p, 0.16 * hgt, static_cast<float>(0.75 * std::pow(1.0 - std::max(0.0, above) / reach, 2.0)));
    };
    if (character_) {
      draw_character_shadows(cpose_);
      for (const Figure& f : troupe_) {
        blob(f.pose.bones[0], 0.45 * hgt, 0.35f);
        draw_character_shadows(f.pose);
      }
    } else {
      for (size_t j = 0; j < joints_.size(); ++j) {
        contact(joints_[j]);
        if (skeleton_.joints[j].has_end_site) contact(ends_[j]);
      }
    }
  }
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
}

// Per humanoid bone, the part of its surface near the floor: a blob over it, as wide as it spreads, as
// dark as it is close. Called with the shadow program bound and blending on.
void Renderer::draw_character_shadows(const CharacterPose& cp) {
  const double hgt = height_, reach = 0.1 * hgt;
  auto blob = [&](const Eigen::Vector3d& at, double radius, float alpha) {
    Eigen::Affine3f m = Eigen::Affine3f::Identity();
    m.translate(Eigen::Vector3f(static_cast<float>(at.x()), static_cast<float>(floor_y_ + 0.002 * hgt), static_cast<float>(at.z())));
    m.scale(Eigen::Vector3f(static_cast<float>(radius), 1.0f, static_cast<float>(radius)));
    draw_mesh(quad_, m.matrix(), last_vp_, {0, 0, 0, alpha});
  };
  std::array<Eigen::Vector3d, kHumanBones> sum;
  std::array<double, kHumanBones> lowest;
  std::array<int, kHumanBones> n{};
  sum.fill(Eigen::Vector3d::Zero());
  lowest.fill(1e300);
  const auto& bone = character_->sample_bone();
  for (size_t k = 0; k < cp.samples.size(); ++k) {
    const Eigen::Vector3d& p = cp.samples[k];
    if (p.y() - floor_y_ >= reach) continue;
    const auto b = static_cast<size_t>(bone[k]);
    sum[b] += p, ++n[b], lowest[b] = std::min(lowest[b], p.y());
  }
  for (size_t b = 0; b < kHumanBones; ++b) {
    if (!n[b]) continue;
    const Eigen::Vector3d c = sum[b] / n[b];
    double spread = 0;
    for (size_t k = 0; k < cp.samples.size(); ++k)
      if (static_cast<size_t>(bone[k]) == b && cp.samples[k].y() - floor_y_ < reach)
        spread = std::max(spread, Eigen::Vector2d(cp.samples[k].x() - c.x(), cp.samples[k].z() - c.z()).norm());
    const double above = std::max(0.0, lowest[b] - floor_y_);
    blob(c, 2.4 * spread + 0.08 * hgt, static_cast<float>(0.7 * std::pow(1.0 - above / reach, 2.0)));
  }
}

void Renderer::set_lights(unsigned lit, const OrbitCamera& cam) {
  glUseProgram(lit);
  const Eigen::Vector3f eye = cam.eye(height_).cast<float>();
  glUniform3fv(glGetUniformLocation(lit, "eye"), 1, eye.data());
  if (look_ == Look::Stage) {
    // The key follows the camera: from above and to the left of it, whichever way the dancer turns,
    // so the side the audience sees is lit and the rim light draws the rest.
    const Eigen::Vector3d to_eye = (cam.eye(height_) - cam.target).normalized();
    const Eigen::Vector3d left = Eigen::Vector3d::UnitY().cross(to_eye).normalized();
    const Eigen::Vector3f key = (to_eye + 0.7 * left + 1.1 * Eigen::Vector3d::UnitY()).normalized().cast<float>();
    glUniform3fv(glGetUniformLocation(lit, "key_dir"), 1, key.data());
    const auto g = static_cast<float>(light_gain_);
    glUniform3f(glGetUniformLocation(lit, "key_col"), 1.0f * g, 0.9f * g, 0.78f * g);
    glUniform3f(glGetUniformLocation(lit, "rim_col"), 0.35f, 0.55f, 1.0f);
    glUniform1f(glGetUniformLocation(lit, "ambient"), 0.06f);
    glUniform1f(glGetUniformLocation(lit, "sky_k"), 0.08f);
  } else {
    glUniform3f(glGetUniformLocation(lit, "key_dir"), 0.4f, 1.0f, 0.7f);
    glUniform3f(glGetUniformLocation(lit, "key_col"), 0.65f, 0.65f, 0.65f);
    glUniform3f(glGetUniformLocation(lit, "rim_col"), 0.0f, 0.0f, 0.0f);
    glUniform1f(glGetUniformLocation(lit, "ambient"), 0.25f);
    glUniform1f(glGetUniformLocation(lit, "sky_k"), 0.2f);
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
