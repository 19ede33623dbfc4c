// SPDX-License-Identifier: MIT
#pragma once
// The viewer's window (GLFW): an orbit camera driven by the seed's mouse
// events, play/pause/step/restart keys, an on-screen label band, and
// screenshots of what the window showed. Only view_window.cpp includes GLFW.
#include <functional>
#include <memory>
#include <string>

#include "signts/codec/bone_set.hpp"
#include "signts/core/result.hpp"
#include "signts/live/events.hpp"
#include "signts/render/image.hpp"
#include "signts/render/scene.hpp"

namespace signts::tools {

/// Orbit/pan/zoom around a target point; camera() gives the seed's Camera.
/// The default state reproduces Scene::standard()'s camera exactly.
struct OrbitCamera {
  explicit OrbitCamera(const render::Camera& start);
  void orbit(double dx_px, double dy_px);  ///< left drag: yaw and pitch, 0.3 degrees a pixel
  void pan(double dx_px, double dy_px);    ///< right (or shift-left) drag
  void zoom(double wheel_steps);           ///< wheel: 10 % closer a step
  render::Camera camera() const;
  render::Camera base;
  glm::vec3 target{0, 0, 0};
  double distance = 1, yaw_deg = 0, pitch_deg = 0;
};

enum class ViewKey { None, PlayPause, Step, Restart, Quit };

class ViewWindow {
 public:
  /// Opens a width x height window titled `title`. Unsupported without a display.
  static core::Result<std::unique_ptr<ViewWindow>> open(int width, int height, const std::string& title);
  ~ViewWindow();
  bool should_close() const;
  void close();
  /// Waits for input at most `seconds`; returns the keys pressed meanwhile, one at a time via on_key.
  void wait_events(double seconds);
  void on_key(std::function<void(ViewKey)> f) { on_key_ = std::move(f); }
  /// The seed's MouseDown/Up/Move/Wheel, after the camera took them.
  void on_mouse(std::function<void(const live::MouseEvent&)> f) { on_mouse_ = std::move(f); }
  /// Draws pose + scene (camera from the orbit) and the label band on top.
  core::Result<void> draw(const codec::BoneSet& pose, render::Scene scene, const std::string& label);
  /// The back buffer as drawn by the last draw() (call before present()).
  render::Image read_pixels() const;
  void present();
  OrbitCamera& orbit() { return orbit_; }
  int width() const { return width_; }
  int height() const { return height_; }
  std::uint64_t mouse_events() const { return mouse_events_; }

  struct Impl;  // GLFW callbacks reach the window through it

 private:
  ViewWindow() = default;
  std::unique_ptr<Impl> impl_;
  OrbitCamera orbit_{render::Camera{}};
  int width_ = 0, height_ = 0;
  std::function<void(ViewKey)> on_key_;
  std::function<void(const live::MouseEvent&)> on_mouse_;
  std::uint64_t mouse_events_ = 0;
  friend struct Impl;
};

}  // namespace signts::tools
