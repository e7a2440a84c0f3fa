#include "viewer_window.hpp"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "gl.hpp"
#include "rt/core/atomic_file.hpp"
#include "rt/core/error.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace d2m::viewer {

struct WindowCallbacks {
  static ViewerWindow* self(GLFWwindow* w) { return static_cast<ViewerWindow*>(glfwGetWindowUserPointer(w)); }
  static void key(GLFWwindow* w, int key, int, int action, int) {
    if (action != GLFW_PRESS) return;
    ViewerWindow* v = self(w);
    switch (key) {
      case GLFW_KEY_SPACE: v->input_.paused = !v->input_.paused; break;
      case GLFW_KEY_F: v->toggle_fullscreen(); break;
      case GLFW_KEY_H: v->hud_on_ = !v->hud_on_; break;
      case GLFW_KEY_C: v->camera_.next_preset(); break;
      case GLFW_KEY_LEFT: v->input_.seek_s -= 5; break;
      case GLFW_KEY_RIGHT: v->input_.seek_s += 5; break;
      case GLFW_KEY_Q:
      case GLFW_KEY_ESCAPE: v->input_.quit = true; break;
      case GLFW_KEY_T:
      case GLFW_KEY_D:
        if (v->key_listener_) v->key_listener_(static_cast<char>('a' + (key - GLFW_KEY_A)));
        break;
      case GLFW_KEY_LEFT_BRACKET:
        if (v->key_listener_) v->key_listener_('[');
        break;
      case GLFW_KEY_RIGHT_BRACKET:
        if (v->key_listener_) v->key_listener_(']');
        break;
      default: break;
    }
  }
  static void button(GLFWwindow* w, int b, int action, int) {
    if (b == GLFW_MOUSE_BUTTON_LEFT) self(w)->dragging_ = action == GLFW_PRESS;
  }
  static void cursor(GLFWwindow* w, double x, double y) {
    ViewerWindow* v = self(w);
    if (v->dragging_) {
      v->camera_.yaw -= 0.008 * (x - v->last_x_);
      v->camera_.pitch = std::clamp(v->camera_.pitch + 0.008 * (y - v->last_y_), -0.2, 1.45);
    }
    v->last_x_ = x, v->last_y_ = y;
  }
  static void scroll(GLFWwindow* w, double, double dy) {
    ViewerWindow* v = self(w);
    v->camera_.distance_scale = std::clamp(v->camera_.distance_scale * std::pow(0.9, dy), 0.8, 12.0);
  }
};

std::shared_ptr<const CharacterModel> load_avatar(const std::string& avatar) {
  if (avatar == "sticks") return nullptr;
  if (avatar.empty() || avatar == "default") {
    const std::string path = CharacterModel::default_path();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      std::fprintf(stderr, "d2m view: the default character (%s) is missing: drawing the bones\n", path.c_str());
      return nullptr;
    }
    return std::make_shared<const CharacterModel>(CharacterModel::load(path));
  }
  return std::make_shared<const CharacterModel>(CharacterModel::load(avatar));
}

namespace {
void glfw_error(int, const char* msg) { std::fprintf(stderr, "d2m view: GLFW: %s\n", msg); }
}  // namespace

ViewerWindow::ViewerWindow(const Skeleton& s, const WindowOptions& o) : opt_(o), hud_on_(o.hud) {
  glfwSetErrorCallback(nullptr);
  if (!glfwInit())
    throw InputError("no display: cannot open a window (is DISPLAY set? use --headless, or run under Xvfb for screenshots)");
  glfwSetErrorCallback(glfw_error);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, o.visible ? GLFW_TRUE : GLFW_FALSE);
  GLFWmonitor* mon = nullptr;
  if (o.fullscreen && o.visible) {
    int n = 0;
    GLFWmonitor** mons = glfwGetMonitors(&n);
    if (n == 0) {
      glfwTerminate();
      throw InputError("no monitor for --fullscreen");
    }
    if (o.monitor < 0 || o.monitor >= n) {
      glfwTerminate();
      throw InputError("--monitor " + std::to_string(o.monitor) + ": there are " + std::to_string(n) + " monitors");
    }
    mon = mons[o.monitor];
  }
  int ww = o.width, wh = o.height;
  if (mon) {
    const GLFWvidmode* m = glfwGetVideoMode(mon);
    ww = m->width, wh = m->height;
    full_ = true;
  }
  win_ = glfwCreateWindow(ww, wh, o.title.c_str(), mon, nullptr);
  if (!win_) {
    glfwTerminate();
    throw InputError("cannot create an OpenGL 3.3 core window on this display");
  }
  glfwMakeContextCurrent(win_);
  glfwSwapInterval(o.visible ? 1 : 0);
  glfwSetWindowUserPointer(win_, this);
  glfwSetKeyCallback(win_, WindowCallbacks::key);
  glfwSetMouseButtonCallback(win_, WindowCallbacks::button);
  glfwSetCursorPosCallback(win_, WindowCallbacks::cursor);
  glfwSetScrollCallback(win_, WindowCallbacks::scroll);
  // Offscreen target of the requested size (the screenshot's size, whatever the window became).
  w_ = ww, h_ = wh;
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glGenRenderbuffers(1, &color_);
  glBindRenderbuffer(GL_RENDERBUFFER, color_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w_, h_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  glGenRenderbuffers(1, &depth_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w_, h_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    glfwDestroyWindow(win_);
    glfwTerminate();
    throw InputError("the OpenGL driver cannot render offscreen");
  }
  renderer_ = std::make_unique<Renderer>(s, o.character.get());
  renderer_->set_look(o.look);
}

ViewerWindow::~ViewerWindow() {
  renderer_.reset();
  if (win_) {
    glDeleteFramebuffers(1, &fbo_);
    glDeleteRenderbuffers(1, &color_);
    glDeleteRenderbuffers(1, &depth_);
    glfwDestroyWindow(win_);
  }
  glfwTerminate();
}

bool ViewerWindow::closed() const { return glfwWindowShouldClose(win_); }

void ViewerWindow::toggle_fullscreen() {
  if (!opt_.visible) return;
  if (!full_) {
    int n = 0;
    GLFWmonitor** mons = glfwGetMonitors(&n);
    if (n == 0) return;
    GLFWmonitor* m = mons[std::clamp(opt_.monitor, 0, n - 1)];
    glfwGetWindowPos(win_, &saved_x_, &saved_y_);
    glfwGetWindowSize(win_, &saved_w_, &saved_h_);
    const GLFWvidmode* mode = glfwGetVideoMode(m);
    glfwSetWindowMonitor(win_, m, 0, 0, mode->width, mode->height, mode->refreshRate);
    full_ = true;
  } else {
    glfwSetWindowMonitor(win_, nullptr, saved_x_, saved_y_, saved_w_ ? saved_w_ : opt_.width, saved_h_ ? saved_h_ : opt_.height, 0);
    full_ = false;
  }
}

InputState ViewerWindow::frame(const Pose& pose, const HudInfo& hud, double dt) {
  glfwMakeContextCurrent(win_);
  renderer_->set_pose(pose);
  return draw_frame(hud, dt);
}

InputState ViewerWindow::frame(const std::vector<Pose>& poses, const std::vector<bool>& mirror, const HudInfo& hud, double dt) {
  glfwMakeContextCurrent(win_);
  renderer_->set_poses(poses, mirror);
  return draw_frame(hud, dt);
}

InputState ViewerWindow::draw_frame(const HudInfo& hud, double dt) {
  if (opt_.look == Look::Stage && opt_.show) {
    director_.update(opt_.cues ? opt_.cues(hud.time_s) : StageCues{}, dt, camera_);
    renderer_->set_light_gain(director_.light_gain());
  }
  camera_.follow(renderer_->troupe_centre(), renderer_->floor_y(), renderer_->body_height(), dt);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  const double shot = camera_.distance_scale;
  camera_.distance_scale *= 1.0 + 0.6 * renderer_->troupe_extent() / renderer_->body_height();
  renderer_->draw(w_, h_, camera_, hud_on_ ? &hud : nullptr, opt_.background, opt_.floor && opt_.background[3] >= 1.0f);
  camera_.distance_scale = shot;
  if (opt_.visible) {
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(win_, &fw, &fh);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    // Keep the aspect: letterbox into the window.
    const double s = std::min(static_cast<double>(fw) / w_, static_cast<double>(fh) / h_);
    const int dw = static_cast<int>(w_ * s), dh = static_cast<int>(h_ * s);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glBlitFramebuffer(0, 0, w_, h_, (fw - dw) / 2, (fh - dh) / 2, (fw - dw) / 2 + dw, (fh - dh) / 2 + dh, GL_COLOR_BUFFER_BIT, GL_LINEAR);
    glfwSwapBuffers(win_);
  } else {
    glFinish();
  }
  glfwPollEvents();
  if (glfwWindowShouldClose(win_)) input_.closed = true;
  InputState out = input_;
  input_.seek_s = 0;
  return out;
}

std::vector<unsigned char> ViewerWindow::pixels() const {
  glfwMakeContextCurrent(win_);
  const int ch = channels();
  std::vector<unsigned char> rgb(static_cast<size_t>(w_) * static_cast<size_t>(h_) * static_cast<size_t>(ch));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w_, h_, ch == 4 ? GL_RGBA : GL_RGB, GL_UNSIGNED_BYTE, rgb.data());
  // GL's rows start at the bottom.
  const size_t row = static_cast<size_t>(w_) * static_cast<size_t>(ch);
  for (int y = 0; y < h_ / 2; ++y)
    std::swap_ranges(rgb.begin() + static_cast<long>(y * row), rgb.begin() + static_cast<long>((y + 1) * row),
                     rgb.begin() + static_cast<long>((h_ - 1 - y) * row));
  return rgb;
}

void ViewerWindow::save_png(const std::string& path) const {
  const auto rgb = pixels();
  write_path_atomically(path, [&](const std::string& tmp) {
    if (!stbi_write_png(tmp.c_str(), w_, h_, channels(), rgb.data(), w_ * channels())) throw InputError("cannot write " + path);
  });
}

}  // namespace d2m::viewer
