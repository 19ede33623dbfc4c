// SPDX-License-Identifier: MIT
#pragma once
// What the live Receiver reports (value types; no sockets).
#include <chrono>
#include <cstdint>
#include <vector>

#include "signts/codec/clip.hpp"
#include "signts/codec/stream.hpp"
#include "signts/render/scene.hpp"  // the seed's Colour, Camera, Light value types (header only)

namespace signts::live {

using Clock = std::chrono::steady_clock;

/// The seed's receiver scene properties. Empty `lights` means the
/// renderer's standard lights.
struct ViewProperties {
  render::Colour back_color{0.50f, 0.58f, 0.66f, 1};    ///< BackColor
  render::Camera camera;                                ///< Camera
  std::vector<render::Light> lights;                    ///< Lights
  render::Colour global_light{0.22f, 0.22f, 0.24f, 1};  ///< GlobalLight
};

/// One decoded frame: the BoneSet (local bone values) and its time.
struct DecodedPose {
  codec::Frame frame;             ///< pts_90k set: frame_number × 90000 / fps
  std::int64_t frame_number = 0;  ///< in the session (frame 0 = the transmitter's first)
  double time_s = 0;              ///< frame_number / fps
  Clock::time_point arrival;      ///< when the datagram completing its unit arrived
  std::uint64_t session = 0;      ///< count of sessions seen, 1 = the first
  /// The decoder repeated the last pose: the unit depends on one that was lost
  /// (v4 holds until the next key frame, docs/format/v4.md §7).
  bool held = false;
};

/// Frames that never arrived (or could not be decoded), found when the next
/// decodable access unit came.
struct LossEvent {
  std::int64_t first_frame = 0;  ///< first missing frame number
  std::int64_t frames = 0;       ///< how many
  double time_s = 0;             ///< first_frame / fps
};

/// A new session (the transmitter restarted) or a changed stream header.
struct StreamStarted {
  bool new_session = false;  ///< false: same session, the header changed
  std::uint8_t session_id = 0;
  codec::CodecId codec = codec::CodecId::V1;
  codec::FrameRate rate;
};

/// A complete unit, for a live muxer: the payload of one stream unit with
/// its frame number, presentation time and arrival time.
struct ReceivedUnit {
  codec::UnitType type = codec::UnitType::AccessUnit;
  std::vector<std::uint8_t> payload;  ///< unit_payload (docs/format/stream.md §2)
  std::int64_t frame_number = 0;      ///< first frame (headers: the next frame)
  std::size_t frames = 0;             ///< frames in the access unit (0 for headers)
  std::int64_t pts_90k = 0;           ///< frame_number × 90000 / fps (0 before the first header)
  Clock::time_point arrival;
};

/// The seed's mouse events. `buttons`: 1 button 1, 2 button 2, 4 button 3.
struct MouseEvent {
  enum class Kind { Down, Up, Move, Wheel } kind = Kind::Move;
  bool shift = false;
  bool control = false;
  int buttons = 0;
  long x = 0, y = 0;
  double wheel = 0;  ///< wheel steps, for Kind::Wheel
};

}  // namespace signts::live
