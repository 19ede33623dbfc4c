// SPDX-License-Identifier: MIT
#include "frame_source.hpp"

#include <algorithm>
#include <cmath>

#include "signts/codec/rotation.hpp"

namespace signts::live::detail {
namespace {

codec::Bone blend(const codec::Bone& a, const codec::Bone& b, float s) {
  const glm::quat qa = codec::quat_from_matrix(glm::mat3(a.x_axis, a.y_axis, a.z_axis));
  const glm::quat qb = codec::quat_from_matrix(glm::mat3(b.x_axis, b.y_axis, b.z_axis));
  const glm::mat3 m = codec::matrix_from_quat(glm::slerp(qa, qb, s));
  codec::Bone out;
  out.length = a.length + (b.length - a.length) * s;
  out.x_axis = m[0];
  out.y_axis = m[1];
  out.z_axis = m[2];
  out.position = a.position + (b.position - a.position) * s;
  return out;
}

}  // namespace

std::deque<codec::Frame> ease_between(const codec::Frame& a, const codec::Frame& b, int transition_frames) {
  std::deque<codec::Frame> out;
  if (a.bones == b.bones || a.bones.size() != b.bones.size()) return out;
  for (int i = 1; i <= transition_frames; ++i) {
    const float t = static_cast<float>(i) / static_cast<float>(transition_frames + 1);
    const float s = t * t * (3 - 2 * t);  // smoothstep: zero velocity at both ends
    codec::Frame f;
    f.bones.resize(a.bones.size());
    for (std::size_t j = 0; j < a.bones.size(); ++j) f.bones[j] = blend(a.bones[j], b.bones[j], s);
    out.push_back(std::move(f));
  }
  return out;
}

FrameSource::FrameSource(codec::Frame rest, codec::FrameRate out_rate, int transition_frames)
    : rest_(std::move(rest)), rate_(out_rate), transition_frames_(transition_frames), last_(rest_) {}

void FrameSource::configure(codec::Frame rest, codec::FrameRate out_rate, int transition_frames) {
  rest_ = std::move(rest);
  rate_ = out_rate;
  transition_frames_ = transition_frames;
  if (!current_ && transition_.empty()) last_ = rest_;
}

void FrameSource::clear() {
  queue_.clear();
  if (current_) {
    current_.reset();
    transition_ = ease_between(last_, rest_, transition_frames_);
  }
}

codec::Frame FrameSource::sample(std::size_t k) const {
  const auto& frames = current_->clip.frames;
  if (step_ == 1.0) return frames[k];
  const auto i = static_cast<std::size_t>(std::llround(static_cast<double>(k) * step_));
  return frames[std::min(i, frames.size() - 1)];
}

void FrameSource::begin_next_clip() {
  current_ = std::move(queue_.front());
  queue_.pop_front();
  const std::size_t n = current_->clip.frames.size();
  step_ = current_->speed * current_->clip.rate.fps() / rate_.fps();
  k_ = 0;
  length_ = step_ == 1.0 ? n : static_cast<std::size_t>(std::floor(static_cast<double>(n - 1) / step_)) + 1;
  transition_ = ease_between(last_, sample(0), transition_frames_);
}

FrameSource::Next FrameSource::next() {
  Next nx;
  if (!transition_.empty()) {
    nx.frame = std::move(transition_.front());
    transition_.pop_front();
  } else if (current_) {
    nx.frame = sample(k_++);
    nx.clip_frame = true;
    nx.clip_finished = k_ >= length_;
    if (nx.clip_finished) {
      current_.reset();
      last_ = nx.frame;
      if (!queue_.empty())
        begin_next_clip();
      else
        transition_ = ease_between(nx.frame, rest_, transition_frames_);
    }
  } else if (!queue_.empty()) {
    begin_next_clip();
    return next();
  } else {
    nx.frame = rest_;
  }
  last_ = nx.frame;
  return nx;
}

}  // namespace signts::live::detail
