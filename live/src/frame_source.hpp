// SPDX-License-Identifier: MIT
#pragma once
// What the transmitter sends each frame period: the queued clips' frames
// (unchanged at speed 1), eased transition frames between them and the rest
// pose, and the rest pose when nothing is queued. Not thread-safe: the
// Transmitter guards it with its mutex. Private to live/.
#include <cstddef>
#include <deque>
#include <optional>

#include "signts/codec/clip.hpp"

namespace signts::live::detail {

struct QueuedClip {
  codec::Clip clip;
  double speed = 1.0;
};

/// `transition_frames` frames strictly between a and b, eased with smoothstep
/// (slerp of each bone's rotation, lerp of length and position). Empty when
/// a and b are equal.
std::deque<codec::Frame> ease_between(const codec::Frame& a, const codec::Frame& b, int transition_frames);

class FrameSource {
 public:
  FrameSource(codec::Frame rest, codec::FrameRate out_rate, int transition_frames);
  /// New rest pose, output rate and transition length; keeps the queue.
  void configure(codec::Frame rest, codec::FrameRate out_rate, int transition_frames);
  void enqueue(QueuedClip clip) { queue_.push_back(std::move(clip)); }
  /// Empties the queue and ends the current clip (easing back to rest).
  void clear();
  std::size_t queued() const { return queue_.size() + (current_ ? 1 : 0); }
  std::size_t waiting() const { return queue_.size(); }
  const std::deque<QueuedClip>& queue() const { return queue_; }

  struct Next {
    codec::Frame frame;
    bool clip_frame = false;     ///< one of a clip's own frames
    bool clip_finished = false;  ///< the last frame of a clip
  };
  Next next();

 private:
  void begin_next_clip();
  codec::Frame sample(std::size_t k) const;
  codec::Frame rest_;
  codec::FrameRate rate_;
  int transition_frames_;
  std::deque<QueuedClip> queue_;
  std::optional<QueuedClip> current_;
  std::size_t k_ = 0, length_ = 0;
  double step_ = 1.0;
  std::deque<codec::Frame> transition_;
  codec::Frame last_;
};

}  // namespace signts::live::detail
