// SPDX-License-Identifier: MIT
#pragma once
// Clip-level steps of the import pipeline: gap filling for missing data, One
// Euro smoothing and resampling (docs/format/import.md §Missing data,
// §Smoothing, §Resampling). All work on local bone values of a Clip.
#include <string>
#include <vector>

#include "signts/codec/clip.hpp"
#include "signts/core/result.hpp"

namespace signts::import {

/// Missing data: a gap of at most `bridge_s` between two good frames is
/// bridged by slerp; a longer gap holds the last good value for `hold_s`,
/// then eases to rest over `ease_s`, and eases from rest into the next good
/// value over the `ease_s` before it. Frames in a gap stay flagged invalid.
struct GapPolicy {
  double bridge_s = 0.4;
  double hold_s = 0.25;
  double ease_s = 0.4;
};

/// Which bones one fit unit drives, and in which frames it was measured.
struct FitUnit {
  std::vector<std::size_t> bones;
  std::vector<bool> present;  ///< one entry per frame
};

/// Fills the frames where a unit is not present, per GapPolicy.
void fill_gaps(codec::Clip& clip, const std::vector<FitUnit>& units, const GapPolicy& policy);

/// One Euro filter (Casiez et al., CHI 2012) on each bone's local rotation
/// (quaternion, hemisphere-aligned, renormalised; cutoff driven by angular
/// speed) and position. Defaults: min cutoff 1 Hz, beta 0.007 (per mm or rad/s).
struct SmoothingOptions {
  bool enabled = false;
  double min_cutoff_hz = 1.0;
  double beta = 0.007;
  double d_cutoff_hz = 1.0;
  std::string describe() const;  ///< "none" or "one-euro mincutoff=1 beta=0.007 dcutoff=1"
};
/// Parses "one-euro", "one-euro:MINCUTOFF,BETA" or "none" (InvalidArgument otherwise).
core::Result<SmoothingOptions> parse_smoothing(const std::string& text);
void smooth_one_euro(codec::Clip& clip, const SmoothingOptions& options);

/// Resamples to `fps` (> 0): output frame k is at t = k / fps; per bone, slerp
/// of the rotation and lerp of the position between the two source frames
/// around t. Output validity per group = both neighbours valid. Lengths are
/// kept. Returns the method text stored in meta "resample".
std::string resample(codec::Clip& clip, double fps);
/// The frames resample(clip, fps) would make.
std::size_t resampled_frames(const codec::Clip& clip, double fps);
/// At most this many output frames per source frame (plus this many): more
/// says the source's rate is wrong (a BVH frame time of an hour), and would
/// take memory no file justifies; import_file() refuses it (BadValue).
inline constexpr std::size_t kMaxResampleGrowth = 64;

/// What the continuity guard changed, in frames.
struct ContinuityCounts {
  std::size_t flagged = 0;  ///< frames with a step limited and its group flagged invalid
  std::size_t fingers = 0;  ///< frames with a finger segment's step mended, the hand kept valid
};

/// Continuity guard: a bone whose local rotation turns by more than
/// `max_deg` between consecutive frames (a tracking glitch: 80° per frame is
/// ~2000°/s at 25 fps) is limited to `max_deg` toward its new value, and its
/// group is flagged invalid in that frame. A finger segment (a hand bone other
/// than the wrist) keeps its hand valid: one that leaves for a frame and comes
/// back is put half way between its neighbours, one that stays away is limited
/// (a keypoint tracker that misplaces one point of a curled finger otherwise
/// lost the whole hand in that frame, and twice as many frames once resampled).
ContinuityCounts limit_rotation_steps(codec::Clip& clip, double max_deg = 80.0);

/// Frame rate ratio for a real rate: integers exactly, NTSC rates as N*1000/1001, else /1000.
codec::FrameRate rate_from_fps(double fps);

}  // namespace signts::import
