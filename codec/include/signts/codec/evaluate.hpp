// SPDX-License-Identifier: MIT
#pragma once
// Codec evaluation metrics (docs/codecs.md "Metrics"): orientation error,
// object-space error of bone end points and fingertips, the ACL-comparable
// shell error (three virtual vertices 30 mm along each bone's axes), face-point
// error, and elementary-stream bitrate. Frames or groups flagged invalid in the
// original are left out.
#include <array>
#include <cstddef>
#include <vector>

#include "signts/codec/clip.hpp"

namespace signts::codec {

struct ErrorStats {
  double max = 0;
  double p99 = 0;
  double rms = 0;
  std::size_t samples = 0;
};

struct GroupErrors {
  ErrorStats orient_deg;  ///< object-space orientation of every bone, degrees
  ErrorStats end_mm;      ///< object-space bone end points (joint + length * Y')
  ErrorStats tip_mm;      ///< the fingertips (end of each distal bone); hands only
  ErrorStats shell_mm;    ///< max over 3 virtual vertices at 30 mm along X', Y', Z'
  ErrorStats face_mm;     ///< object-space face-point positions; face only
};

struct ErrorReport {
  GroupErrors overall;
  std::array<GroupErrors, kGroupCount> groups;
  std::size_t frames_compared = 0;
};

inline constexpr float kShellDistanceMm = 30.0f;

/// Compares decoded frames with the original, frame by frame (the shorter
/// length wins), using the original's hierarchy and validity flags.
ErrorReport compare_clips(const Clip& original, const Clip& decoded);

/// How much a group's points move, in object space (the bones' end points, the
/// face points' positions):
/// the RMS of their step from one frame to the next and of the second
/// difference (p[t] - 2 p[t-1] + p[t-2], what a constant-velocity predictor
/// misses). Smooth motion has a second difference far below its step; a
/// tracker's jitter has both alike. Only runs of frames with the group valid count.
struct MotionActivity {
  double step_mm_rms = 0;
  double accel_mm_rms = 0;
  std::size_t samples = 0;  ///< second differences counted (points x frames)
};

/// The activity of each group of `clip` (the input of an evaluation).
std::array<MotionActivity, kGroupCount> measure_activity(const Clip& clip);

struct RateStats {
  double kbps_mean = 0;  ///< all access-unit bytes over the clip duration
  double kbps_peak = 0;  ///< most bytes in any window of one second of frames
  std::size_t bytes = 0;
};

/// Elementary-stream rate of access units (sizes and the index of each unit's
/// first frame) for a clip of `frames` frames at `rate`. For the peak, a unit's
/// bytes are spread evenly over the frames it carries (a v3 group over its 8
/// frames); the 1-s window holds round(fps) frames.
RateStats es_rate(const std::vector<std::size_t>& unit_bytes, const std::vector<std::size_t>& first_frame,
                  FrameRate rate, std::size_t frames);

}  // namespace signts::codec
