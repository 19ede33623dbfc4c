// SPDX-License-Identifier: MIT
// Motion generator. A "sign" is a random target (arm posture, handshape,
// wrist, face) held for 0.5-0.9 s; postures blend with a smoothstep and carry
// a small oscillation, like the movement component of a sign.
#include "signts/codec/generator.hpp"

#include <array>
#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <vector>

#include "signts/codec/rotation.hpp"

namespace signts::codec {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// xorshift32: tiny, platform-independent.
class Rng {
 public:
  explicit Rng(std::uint32_t seed) : s_(seed ? seed * 2654435761u : 0x9E3779B9u) {}
  double uniform() {  // [0, 1)
    s_ ^= s_ << 13;
    s_ ^= s_ >> 17;
    s_ ^= s_ << 5;
    return static_cast<double>(s_) / 4294967296.0;
  }
  double range(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint32_t s_;
};

// Flexion (rad) of MCP, PIP, DIP for each finger, per handshape.
struct Handshape {
  std::array<std::array<float, 3>, 5> flex;
  std::array<float, 5> spread;
};
const std::array<Handshape, 6> kShapes = {{
    {{{{0.1f, 0.1f, 0.0f}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}}},
     {{0.1f, 0.1f, 0, -0.1f, -0.2f}}},  // flat
    {{{{0.6f, 0.5f, 0.6f}, {1.4f, 1.6f, 1.1f}, {1.5f, 1.6f, 1.1f}, {1.5f, 1.6f, 1.1f}, {1.5f, 1.6f, 1.1f}}},
     {{0, 0, 0, 0, 0}}},  // fist
    {{{{0.6f, 0.5f, 0.6f}, {0, 0, 0}, {1.5f, 1.6f, 1.1f}, {1.5f, 1.6f, 1.1f}, {1.5f, 1.6f, 1.1f}}},
     {{0, 0, 0, 0, 0}}},  // index point
    {{{{0.6f, 0.5f, 0.6f}, {0, 0, 0}, {0, 0, 0}, {1.5f, 1.6f, 1.1f}, {1.5f, 1.6f, 1.1f}}},
     {{0, 0.25f, -0.25f, 0, 0}}},  // V
    {{{{0.3f, 0.4f, 0.3f}, {0.4f, 1.2f, 0.9f}, {0.4f, 1.2f, 0.9f}, {0.4f, 1.2f, 0.9f}, {0.4f, 1.2f, 0.9f}}},
     {{0.2f, 0.1f, 0, -0.1f, -0.2f}}},  // claw
    {{{{0.5f, 0.6f, 0.5f}, {0.8f, 0.9f, 0.6f}, {0.7f, 0.8f, 0.6f}, {0.6f, 0.8f, 0.6f}, {0.5f, 0.8f, 0.6f}}},
     {{0, 0, 0, 0, 0}}},  // O
}};

struct Target {  // one hand's part of a sign
  float shoulder_flex, shoulder_abduct, shoulder_twist, elbow, wrist_flex, wrist_dev, pronation;
  int shape;
};

struct Sign {
  double start, length;
  Target hand[2];
  float mouth_open, brow_raise, head_nod, head_turn;
};

Target random_target(Rng& r, bool dominant) {
  Target t{};
  t.shoulder_flex = static_cast<float>(r.range(dominant ? 0.3 : 0.1, dominant ? 1.1 : 0.7));
  t.shoulder_abduct = static_cast<float>(r.range(0.05, 0.5));
  t.shoulder_twist = static_cast<float>(r.range(-0.4, 0.4));
  t.elbow = static_cast<float>(r.range(dominant ? 1.2 : 0.6, 2.1));
  t.wrist_flex = static_cast<float>(r.range(-0.5, 0.5));
  t.wrist_dev = static_cast<float>(r.range(-0.3, 0.3));
  t.pronation = static_cast<float>(r.range(-1.0, 1.0));
  t.shape = static_cast<int>(r.uniform() * static_cast<double>(kShapes.size()));
  return t;
}

std::vector<Sign> plan_signs(double seconds, std::uint32_t seed) {
  Rng r(seed);
  std::vector<Sign> signs;
  double t = 0;
  while (t < seconds + 1.0) {
    Sign s{};
    s.start = t;
    s.length = r.range(0.5, 0.9);
    s.hand[0] = random_target(r, false);
    s.hand[1] = random_target(r, true);
    s.mouth_open = static_cast<float>(r.range(0, 12));
    s.brow_raise = static_cast<float>(r.range(-2, 6));
    s.head_nod = static_cast<float>(r.range(-0.12, 0.12));
    s.head_turn = static_cast<float>(r.range(-0.15, 0.15));
    signs.push_back(s);
    t += s.length;
  }
  return signs;
}

float mixf(float a, float b, float w) { return a + (b - a) * w; }

/// Rotates a bone by `angle` about one of its own rest axes (0 X', 1 Y', 2 Z').
void turn(Bone& b, int axis, float angle) {
  if (angle == 0) return;
  const glm::mat3 m(b.x_axis, b.y_axis, b.z_axis);
  glm::vec3 a(0);
  a[axis] = 1;
  const glm::mat3 r = m * glm::mat3_cast(glm::angleAxis(angle, a));
  b.x_axis = r[0];
  b.y_axis = r[1];
  b.z_axis = r[2];
}

Target blend(const Target& a, const Target& b, float w, std::array<std::array<float, 3>, 5>& flex,
             std::array<float, 5>& spread) {
  Target t{};
  t.shoulder_flex = mixf(a.shoulder_flex, b.shoulder_flex, w);
  t.shoulder_abduct = mixf(a.shoulder_abduct, b.shoulder_abduct, w);
  t.shoulder_twist = mixf(a.shoulder_twist, b.shoulder_twist, w);
  t.elbow = mixf(a.elbow, b.elbow, w);
  t.wrist_flex = mixf(a.wrist_flex, b.wrist_flex, w);
  t.wrist_dev = mixf(a.wrist_dev, b.wrist_dev, w);
  t.pronation = mixf(a.pronation, b.pronation, w);
  const auto& sa = kShapes[static_cast<std::size_t>(a.shape)];
  const auto& sb = kShapes[static_cast<std::size_t>(b.shape)];
  for (std::size_t f = 0; f < 5; ++f) {
    for (std::size_t k = 0; k < 3; ++k) flex[f][k] = mixf(sa.flex[f][k], sb.flex[f][k], w);
    spread[f] = mixf(sa.spread[f], sb.spread[f], w);
  }
  return t;
}

void pose_hand_and_arm(std::vector<Bone>& bones, int side, const Target& t,
                       const std::array<std::array<float, 3>, 5>& flex, const std::array<float, 5>& spread,
                       double phase) {
  const float s = side == 0 ? 1.0f : -1.0f;    // mirror for the right side
  const std::size_t arm = side == 0 ? 7 : 10;  // upper arm; forearm = arm + 1
  const float wobble = static_cast<float>(0.06 * std::sin(phase));
  turn(bones[arm], 2, -t.shoulder_flex - wobble);
  turn(bones[arm], 0, s * t.shoulder_abduct);
  turn(bones[arm], 1, s * t.shoulder_twist);
  turn(bones[arm + 1], 2, -t.elbow + wobble);
  turn(bones[arm + 1], 1, s * t.pronation);
  const Group hand = side == 0 ? Group::LeftHand : Group::RightHand;
  Bone& wrist = bones[wrist_bone(hand)];
  turn(wrist, 2, t.wrist_flex);
  turn(wrist, 0, s * t.wrist_dev);
  const float flex_sign = side == 0 ? -1.0f : 1.0f;
  for (int f = 0; f < 5; ++f) {
    const auto fi = static_cast<std::size_t>(f);
    turn(bones[finger_bone(hand, f, 1)], 2, s * spread[fi]);
    for (int k = 0; k < 3; ++k)
      turn(bones[finger_bone(hand, f, k + 1)], 0, flex_sign * flex[fi][static_cast<std::size_t>(k)]);
  }
}

void pose_face(std::vector<Bone>& bones, const Skeleton& sk, float mouth, float brow, double t) {
  auto move = [&](const char* name, glm::vec3 d, float tilt) {
    const int i = sk.find(name);
    if (i < 0) return;
    Bone& b = bones[static_cast<std::size_t>(i)];
    b.position += d;
    turn(b, 0, tilt);
  };
  const double blink_phase = std::fmod(t, 3.1);
  const float blink = blink_phase < 0.15 ? static_cast<float>(std::sin(blink_phase / 0.15 * kPi)) : 0.0f;
  move("face_chin", {0, -mouth, -0.2f * mouth}, -0.02f * mouth);
  move("face_lip_upper_outer", {0, 0.15f * mouth, 0.05f * mouth}, 0.01f * mouth);
  move("face_lip_lower_outer", {0, -0.9f * mouth, 0}, -0.02f * mouth);
  move("face_lip_lower_inner", {0, -0.8f * mouth, 0}, -0.02f * mouth);
  move("face_lip_upper_inner", {0, 0.1f * mouth, 0}, 0.01f * mouth);
  move("face_mouth_left", {0.3f * mouth, -0.3f * mouth, 0}, 0);
  move("face_mouth_right", {-0.3f * mouth, -0.3f * mouth, 0}, 0);
  for (const char* n :
       {"face_brow_right_mid", "face_brow_right_inner", "face_brow_left_mid", "face_brow_left_inner"})
    move(n, {0, brow, 0}, 0.02f * brow);
  move("face_forehead", {0, 0.3f * brow, 0}, 0);
  move("face_lid_right_upper", {0, -9 * blink + 0.5f * brow, 0}, -0.5f * blink);
  move("face_lid_left_upper", {0, -9 * blink + 0.5f * brow, 0}, -0.5f * blink);
  move("face_lid_right_lower", {0, 2 * blink, 0}, 0.2f * blink);
  move("face_lid_left_lower", {0, 2 * blink, 0}, 0.2f * blink);
}

}  // namespace

Clip generate_motion(const GeneratorOptions& o) {
  Clip clip;
  clip.rate = o.rate;
  clip.set_meta("source", "signts generate --seed " + std::to_string(o.seed));
  const Skeleton& sk = clip.skeleton;
  const auto signs = plan_signs(o.seconds, o.seed);
  const auto frames = static_cast<std::size_t>(std::llround(o.seconds * o.rate.fps()));
  std::size_t current = 0;
  for (std::size_t n = 0; n < frames; ++n) {
    const double t = static_cast<double>(n) / o.rate.fps();
    while (current + 1 < signs.size() && signs[current + 1].start <= t) ++current;
    const Sign& prev = signs[current == 0 ? 0 : current - 1];
    const Sign& cur = signs[current];
    const double u = std::min(1.0, (t - cur.start) / 0.25);
    const auto w = static_cast<float>(u * u * (3 - 2 * u));  // smoothstep over the first 0.25 s
    std::vector<Bone> bones = sk.rest;
    for (int side = 0; side < 2; ++side) {
      std::array<std::array<float, 3>, 5> flex{};
      std::array<float, 5> spread{};
      const Target tg = blend(prev.hand[side], cur.hand[side], w, flex, spread);
      pose_hand_and_arm(bones, side, tg, flex, spread, t * 2 * kPi * (1.3 + 0.4 * side));
    }
    turn(bones[5], 2, mixf(prev.head_nod, cur.head_nod, w));          // head nod
    turn(bones[5], 1, mixf(prev.head_turn, cur.head_turn, w));        // head turn
    turn(bones[3], 0, static_cast<float>(0.03 * std::sin(t * 0.7)));  // chest sway
    pose_face(bones, sk,
              mixf(prev.mouth_open, cur.mouth_open, w) * static_cast<float>(0.6 + 0.4 * std::sin(t * 9)),
              mixf(prev.brow_raise, cur.brow_raise, w), t);
    clip.frames.push_back(Frame{std::move(bones), kAllGroupsValid});
  }
  return clip;
}

}  // namespace signts::codec
