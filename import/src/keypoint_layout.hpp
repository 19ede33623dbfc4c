// SPDX-License-Identifier: MIT
#pragma once
// Keypoint layouts (MediaPipe Holistic full/reduced, OpenPose BODY_25+70+21,
// COCO-WholeBody) -> one canonical set per frame in our axes (+X the
// signer's left, +Y up, +Z toward the camera). docs/format/import.md §Keypoints.
#include <array>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "signts/import/keypoints.hpp"

namespace signts::import::detail {

enum BodyPoint : std::size_t {
  kNose,
  kLEye,
  kREye,
  kLEar,
  kREar,
  kLShoulder,
  kRShoulder,
  kLElbow,
  kRElbow,
  kLWrist,
  kRWrist,
  kLHip,
  kRHip,
  kBodyPointCount
};

struct Pt {
  glm::dvec3 p{0.0};
  bool ok = false;
  float conf = 0;
};

struct CanonicalFrame {
  std::array<Pt, kBodyPointCount> body;    ///< body space (world landmarks when present, else image)
  std::array<std::array<Pt, 21>, 2> hand;  ///< [0] left, [1] right; image space
  std::array<Pt, 20> face;                 ///< our 20 face points, order of the face bones; image space
};

struct CanonicalSequence {
  std::string layout;  ///< "mediapipe-holistic", "mediapipe-reduced", "openpose-137", "openpose-body25",
                       ///< "openpose-coco18[-hands-face]", "coco-wholebody", "coco-17[-hands-face]", "halpe-26",
                       ///< "halpe-136"
  std::vector<CanonicalFrame> frames;
  bool body_3d = false;              ///< body z is usable
  bool world = false;                ///< body from POSE_WORLD_LANDMARKS
  bool hand_3d[2] = {false, false};  ///< hand z is usable
  double image_mm_per_unit = 1;      ///< image-space scale (shoulder width = 360 mm)
};

/// What the keypoints' x and y are measured in (import.md §7.2), from the points
/// seen (confidence > 0), each by max(|x|, |y|): normalised to the picture
/// (OpenPose --keypoint_scale 3 or 4) when the file has no canvas size, the
/// median is within 1.05 and the 90th percentile within 2 (a few points just
/// outside the picture: ankles below it); pixels when the file gives its canvas,
/// or the median is over 4 (a body in pixels lies hundreds of pixels out);
/// doubtful in between. `median` and `p90` are those two quantiles.
enum class PictureUnits { Pixels, Normalised, Doubtful };
struct PictureUnitsGuess {
  PictureUnits units = PictureUnits::Pixels;
  double median = 0, p90 = 0;
};
PictureUnitsGuess picture_units(const KeypointData& data);

/// A picture's aspect (width / height) from a body whose x and y are each
/// normalised by their own side: the shoulders' width against the height of
/// the shoulders over the hips (0.72 of it on a person facing the camera) and
/// over the eyes (1.5 of it), the median of the frames that show them, both
/// cues averaged; snapped to 16:9, 4:3, 1:1, 3:4 or 9:16 within 8 %. Nullopt
/// without a frame that shows either. `how` says which cues were used.
std::optional<double> estimate_aspect(const KeypointData& data, std::string* how);

/// The MediaPipe FaceMesh index of our face point k (0..19, face bone order).
int face_mesh_index(std::size_t k);

/// Builds the canonical sequence; Unsupported when no known layout matches.
core::Result<CanonicalSequence> canonicalize(const KeypointData& data);

/// How the picture was turned before fitting (docs/format/import.md §7.1).
struct UprightTurn {
  int degrees_cw = 0;     ///< 0, 90, 180 or 270: the picture turned clockwise, as a player turns it
  bool automatic = true;  ///< chosen from the clip (else asked for)
  std::size_t votes = 0;  ///< frames whose head pointed that way (whole votes; a cue of two is half a vote)
  std::size_t cues = 0;   ///< frames with a head or torso direction at all
  int head_quarter = 0;   ///< where the head pointed before: 0 up, 1 right, 2 down, 3 left
};

/// Turns every point about the camera axis by a quarter turn so that the
/// signer stands upright: `requested_cw` 0/90/180/270, or -1 to choose from
/// the clip (the head's direction, frame by frame, from the face and from the
/// body, each half a vote when both are seen; a turn only when at least 60 %
/// of the frames with a direction vote for it).
UprightTurn turn_upright(CanonicalSequence& seq, int requested_cw);

}  // namespace signts::import::detail
