// SPDX-License-Identifier: MIT
#include "view_window.hpp"

#define GLFW_INCLUDE_NONE
#include <GL/gl.h>
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "signts/render/gl_avatar.hpp"

namespace signts::tools {

// ---- OrbitCamera ------------------------------------------------------------
// The camera looks at `target` from `distance` away; yaw turns around +Y,
// pitch lifts it. yaw = pitch = 0 puts it at target - base.direction * distance.

OrbitCamera::OrbitCamera(const render::Camera& start) : base(start) {
  distance = 2500;
  target = start.location + glm::normalize(start.direction) * static_cast<float>(distance);
}

void OrbitCamera::orbit(double dx, double dy) {
  yaw_deg -= dx * 0.3;
  pitch_deg = std::clamp(pitch_deg + dy * 0.3, -85.0, 85.0);
}

void OrbitCamera::pan(double dx, double dy) {
  const render::Camera c = camera();
  const glm::vec3 right = glm::normalize(glm::cross(c.direction, c.up));
  const auto k = static_cast<float>(distance * 0.001);
  target += right * static_cast<float>(-dx) * k + glm::normalize(c.up) * static_cast<float>(dy) * k;
}

void OrbitCamera::zoom(double steps) {
  distance = std::clamp(distance * std::pow(0.9, steps), 200.0, 9000.0);
}

render::Camera OrbitCamera::camera() const {
  if (yaw_deg == 0 && pitch_deg == 0 && distance == 2500 &&
      target == base.location + glm::normalize(base.direction) * 2500.0f)
    return base;  // exactly the starting camera, bit for bit
  const double y = yaw_deg * M_PI / 180, p = pitch_deg * M_PI / 180;
  const glm::vec3 back(static_cast<float>(std::sin(y) * std::cos(p)), static_cast<float>(std::sin(p)),
                       static_cast<float>(std::cos(y) * std::cos(p)));
  render::Camera c = base;
  c.location = target + back * static_cast<float>(distance);
  c.direction = -back;
  c.up = {0, 1, 0};
  return c;
}

// ---- ViewWindow -------------------------------------------------------------

struct ViewWindow::Impl {
  GLFWwindow* window = nullptr;
  render::GlAvatar avatar;
  bool dragging[3] = {false, false, false};
  double last_x = 0, last_y = 0;

  static ViewWindow& self(GLFWwindow* w) { return *static_cast<ViewWindow*>(glfwGetWindowUserPointer(w)); }
  static live::MouseEvent event(GLFWwindow* w, live::MouseEvent::Kind kind, int mods) {
    live::MouseEvent e;
    e.kind = kind;
    e.shift = (mods & GLFW_MOD_SHIFT) != 0;
    e.control = (mods & GLFW_MOD_CONTROL) != 0;
    for (int b = 0; b < 3; ++b)
      if (glfwGetMouseButton(w, b) == GLFW_PRESS) e.buttons |= 1 << b;
    double x = 0, y = 0;
    glfwGetCursorPos(w, &x, &y);
    e.x = std::lround(x);
    e.y = std::lround(y);
    return e;
  }
  static int mods_now(GLFWwindow* w) {
    int m = 0;
    if (glfwGetKey(w, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS || glfwGetKey(w, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS)
      m |= GLFW_MOD_SHIFT;
    if (glfwGetKey(w, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS ||
        glfwGetKey(w, GLFW_KEY_RIGHT_CONTROL) == GLFW_PRESS)
      m |= GLFW_MOD_CONTROL;
    return m;
  }
  static void emit(ViewWindow& v, const live::MouseEvent& e) {
    ++v.mouse_events_;
    if (v.on_mouse_) v.on_mouse_(e);
  }
  static void on_button(GLFWwindow* w, int button, int action, int mods) {
    ViewWindow& v = self(w);
    if (button < 0 || button > 2) return;
    // Drags start from the last position the cursor callback saw, in event
    // order (glfwGetCursorPos would give the live position, ahead of the queue).
    v.impl_->dragging[button] = action == GLFW_PRESS;
    live::MouseEvent e =
        event(w, action == GLFW_PRESS ? live::MouseEvent::Kind::Down : live::MouseEvent::Kind::Up, mods);
    e.x = std::lround(v.impl_->last_x);
    e.y = std::lround(v.impl_->last_y);
    emit(v, e);
  }
  static void on_cursor(GLFWwindow* w, double x, double y) {
    ViewWindow& v = self(w);
    Impl& m = *v.impl_;
    const double dx = x - m.last_x, dy = y - m.last_y;
    m.last_x = x;
    m.last_y = y;
    const int mods = mods_now(w);
    if (m.dragging[0] && !(mods & GLFW_MOD_SHIFT)) v.orbit_.orbit(dx, dy);
    if (m.dragging[1] || m.dragging[2] || (m.dragging[0] && (mods & GLFW_MOD_SHIFT))) v.orbit_.pan(dx, dy);
    live::MouseEvent e = event(w, live::MouseEvent::Kind::Move, mods);
    e.x = std::lround(x);
    e.y = std::lround(y);
    emit(v, e);
  }
  static void on_scroll(GLFWwindow* w, double, double dy) {
    ViewWindow& v = self(w);
    v.orbit_.zoom(dy);
    live::MouseEvent e = event(w, live::MouseEvent::Kind::Wheel, mods_now(w));
    e.wheel = dy;
    emit(v, e);
  }
  static void on_key(GLFWwindow* w, int key, int, int action, int) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
    ViewWindow& v = self(w);
    ViewKey k = ViewKey::None;
    if (key == GLFW_KEY_SPACE) k = ViewKey::PlayPause;
    if (key == GLFW_KEY_RIGHT || key == GLFW_KEY_PERIOD || key == GLFW_KEY_S) k = ViewKey::Step;
    if (key == GLFW_KEY_R || key == GLFW_KEY_HOME) k = ViewKey::Restart;
    if (key == GLFW_KEY_ESCAPE || key == GLFW_KEY_Q) k = ViewKey::Quit;
    if (k != ViewKey::None && v.on_key_) v.on_key_(k);
  }
};

core::Result<std::unique_ptr<ViewWindow>> ViewWindow::open(int width, int height, const std::string& title) {
  if (!glfwInit())
    return core::Error(core::ErrorCode::Unsupported,
                       "cannot open a window (no display? set DISPLAY or use Xvfb)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 2);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 1);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  glfwWindowHint(GLFW_DEPTH_BITS, 24);
  std::unique_ptr<ViewWindow> v(new ViewWindow());
  v->impl_ = std::make_unique<Impl>();
  v->impl_->window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!v->impl_->window) {
    glfwTerminate();
    return core::Error(core::ErrorCode::Unsupported, "cannot create an OpenGL window");
  }
  GLFWwindow* w = v->impl_->window;
  glfwSetWindowUserPointer(w, v.get());
  glfwMakeContextCurrent(w);
  glfwSwapInterval(0);  // the viewer paces itself on the stream's frame rate
  glfwSetMouseButtonCallback(w, Impl::on_button);
  glfwSetCursorPosCallback(w, Impl::on_cursor);
  glfwSetScrollCallback(w, Impl::on_scroll);
  glfwSetKeyCallback(w, Impl::on_key);
  glfwGetFramebufferSize(w, &v->width_, &v->height_);
  render::GlAvatar::init_context();
  return v;
}

ViewWindow::~ViewWindow() {
  if (impl_ && impl_->window) {
    glfwDestroyWindow(impl_->window);
    glfwTerminate();
  }
}

bool ViewWindow::should_close() const { return glfwWindowShouldClose(impl_->window) != 0; }
void ViewWindow::close() { glfwSetWindowShouldClose(impl_->window, GLFW_TRUE); }
void ViewWindow::wait_events(double seconds) { glfwWaitEventsTimeout(std::max(0.0, seconds)); }
void ViewWindow::present() { glfwSwapBuffers(impl_->window); }

core::Result<void> ViewWindow::draw(const codec::BoneSet& pose, render::Scene scene,
                                    const std::string& label) {
  scene.camera = orbit_.camera();
  SIGNTS_RETURN_IF_ERROR(impl_->avatar.draw(pose, scene, width_, height_, width_, height_));
  // The label band: a cairo caption into an image, copied over the top rows.
  constexpr int kBand = 22;
  render::Image band(width_, kBand, {0.08f, 0.08f, 0.10f, 1});
  render::draw_caption(band, 6, 1, label, {.size_px = 15, .shadow = false});
  std::vector<std::uint8_t> flipped(band.rgb.size());
  const std::size_t row = static_cast<std::size_t>(width_) * 3;
  for (int y = 0; y < kBand; ++y)
    std::copy_n(band.rgb.begin() + static_cast<std::ptrdiff_t>(y * row), row,
                flipped.begin() + static_cast<std::ptrdiff_t>((kBand - 1 - y) * row));
  glPushAttrib(GL_ENABLE_BIT);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_LIGHTING);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glRasterPos2f(-1.0f, 1.0f - 2.0f * kBand / static_cast<float>(height_));
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glDrawPixels(width_, kBand, GL_RGB, GL_UNSIGNED_BYTE, flipped.data());
  glPopAttrib();
  glFinish();
  return {};
}

render::Image ViewWindow::read_pixels() const {
  render::Image img(width_, height_);
  std::vector<std::uint8_t> buf(img.rgb.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, width_, height_, GL_RGB, GL_UNSIGNED_BYTE, buf.data());
  const std::size_t row = static_cast<std::size_t>(width_) * 3;
  for (int y = 0; y < height_; ++y)  // GL rows are bottom first
    std::copy_n(buf.begin() + static_cast<std::ptrdiff_t>((height_ - 1 - y) * row), row,
                img.rgb.begin() + static_cast<std::ptrdiff_t>(y * row));
  return img;
}

}  // namespace signts::tools
