// SPDX-License-Identifier: MIT
// .pose export (pose-format v0.2, the MediaPipe Holistic layout): our 78 bones
// as the keypoints a MediaPipe Holistic run would give, for the tools of sign
// language processing (docs/format/import.md §4.1).
//
// READ ME FIRST: the points are the skeleton's own joints (forward kinematics
// of each frame), seen by an orthographic camera in front of the avatar: image
// x = the avatar's left, image y down, z away from the camera, in pixels of a
// 1280x720 canvas framed on the upper body of the clip's rest pose. A group
// not captured in a frame (BAF validity) gives its points confidence 0, as a
// tracker that lost it; points the skeleton has no bone for (heels, toes, 448
// of FaceMesh's 468) are always 0. Nose and ears are placed on the head from
// its length (confidence 0.5: derived, not captured).
#include "signts/import/pose_export.hpp"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <glm/mat3x3.hpp>
#include <string>

#include "keypoint_layout.hpp"
#include "signts/codec/bone_set.hpp"
#include "signts/core/file.hpp"

namespace signts::import {
namespace {

using codec::Group;

constexpr std::uint16_t kWidth = 1280, kHeight = 720;
constexpr float kDerived = 0.5f;  // confidence of the points placed from the head's length

const char* const kPoseNames[33] = {
    "NOSE",        "LEFT_EYE_INNER",  "LEFT_EYE",        "LEFT_EYE_OUTER", "RIGHT_EYE_INNER",
    "RIGHT_EYE",   "RIGHT_EYE_OUTER", "LEFT_EAR",        "RIGHT_EAR",      "MOUTH_LEFT",
    "MOUTH_RIGHT", "LEFT_SHOULDER",   "RIGHT_SHOULDER",  "LEFT_ELBOW",     "RIGHT_ELBOW",
    "LEFT_WRIST",  "RIGHT_WRIST",     "LEFT_PINKY",      "RIGHT_PINKY",    "LEFT_INDEX",
    "RIGHT_INDEX", "LEFT_THUMB",      "RIGHT_THUMB",     "LEFT_HIP",       "RIGHT_HIP",
    "LEFT_KNEE",   "RIGHT_KNEE",      "LEFT_ANKLE",      "RIGHT_ANKLE",    "LEFT_HEEL",
    "RIGHT_HEEL",  "LEFT_FOOT_INDEX", "RIGHT_FOOT_INDEX"};
// MediaPipe's POSE_CONNECTIONS.
constexpr std::uint16_t kPoseLimbs[35][2] = {
    {0, 1},   {1, 2},   {2, 3},   {3, 7},   {0, 4},   {4, 5},   {5, 6},   {6, 8},   {9, 10},
    {11, 12}, {11, 13}, {13, 15}, {15, 17}, {15, 19}, {15, 21}, {17, 19}, {12, 14}, {14, 16},
    {16, 18}, {16, 20}, {16, 22}, {18, 20}, {11, 23}, {12, 24}, {23, 24}, {23, 25}, {24, 26},
    {25, 27}, {26, 28}, {27, 29}, {28, 30}, {29, 31}, {30, 32}, {27, 31}, {28, 32}};
const char* const kHandNames[21] = {"WRIST",
                                    "THUMB_CMC",
                                    "THUMB_MCP",
                                    "THUMB_IP",
                                    "THUMB_TIP",
                                    "INDEX_FINGER_MCP",
                                    "INDEX_FINGER_PIP",
                                    "INDEX_FINGER_DIP",
                                    "INDEX_FINGER_TIP",
                                    "MIDDLE_FINGER_MCP",
                                    "MIDDLE_FINGER_PIP",
                                    "MIDDLE_FINGER_DIP",
                                    "MIDDLE_FINGER_TIP",
                                    "RING_FINGER_MCP",
                                    "RING_FINGER_PIP",
                                    "RING_FINGER_DIP",
                                    "RING_FINGER_TIP",
                                    "PINKY_MCP",
                                    "PINKY_PIP",
                                    "PINKY_DIP",
                                    "PINKY_TIP"};
// MediaPipe's HAND_CONNECTIONS.
constexpr std::uint16_t kHandLimbs[21][2] = {
    {0, 1},   {1, 2},  {2, 3},   {3, 4},   {0, 5},   {5, 6},   {6, 7},  {7, 8},   {5, 9},   {9, 10}, {10, 11},
    {11, 12}, {9, 13}, {13, 14}, {14, 15}, {15, 16}, {13, 17}, {0, 17}, {17, 18}, {18, 19}, {19, 20}};
constexpr std::size_t kFaceMeshPoints = 468;

struct Component {
  std::string name;
  std::vector<std::string> points;
  std::vector<std::array<std::uint16_t, 2>> limbs;
  std::array<std::uint16_t, 3> colour;
};

std::vector<Component> components() {
  std::vector<Component> c(5);
  c[0] = {"POSE_LANDMARKS", {kPoseNames, kPoseNames + 33}, {}, {255, 0, 0}};
  for (const auto& l : kPoseLimbs) c[0].limbs.push_back({l[0], l[1]});
  c[1] = {"FACE_LANDMARKS", {}, {}, {128, 0, 0}};
  for (std::size_t i = 0; i < kFaceMeshPoints; ++i) c[1].points.push_back(std::to_string(i));
  for (int side = 0; side < 2; ++side) {
    Component& h = c[2 + static_cast<std::size_t>(side)];
    h.name = side == 0 ? "LEFT_HAND_LANDMARKS" : "RIGHT_HAND_LANDMARKS";
    h.points.assign(kHandNames, kHandNames + 21);
    h.colour = side == 0 ? std::array<std::uint16_t, 3>{0, 160, 0} : std::array<std::uint16_t, 3>{0, 0, 192};
    for (const auto& l : kHandLimbs) h.limbs.push_back({l[0], l[1]});
  }
  c[4] = c[0];
  c[4].name = "POSE_WORLD_LANDMARKS";
  return c;
}

void put_u16(std::vector<std::uint8_t>& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v & 0xFF));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
void put_u32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF));
}
void put_f32(std::vector<std::uint8_t>& b, float f) {
  std::uint32_t v;
  std::memcpy(&v, &f, 4);
  put_u32(b, v);
}
void put_str(std::vector<std::uint8_t>& b, const std::string& s) {
  put_u16(b, static_cast<std::uint16_t>(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}

struct Point {
  glm::dvec3 p{0.0};  // object space, mm
  float conf = 0;
};

// One frame's keypoints in object space, component by component (the order of components()).
struct FramePoints {
  std::array<Point, 33> pose;
  std::array<Point, kFaceMeshPoints> face;
  std::array<std::array<Point, 21>, 2> hand;
};

class Exporter {
 public:
  Exporter(const codec::Skeleton& skeleton, codec::FrameRate rate) : sk_(skeleton), rate_(rate) {
    auto idx = [&](const char* n) { return static_cast<std::size_t>(sk_.find(n)); };
    for (int s = 0; s < 2; ++s) {
      const std::string p = s == 0 ? "l_" : "r_";
      upper_[s] = idx((p + "upper_arm").c_str());
      fore_[s] = idx((p + "forearm").c_str());
      thigh_[s] = idx((p + "thigh").c_str());
      shin_[s] = idx((p + "shin").c_str());
    }
    head_ = idx("head");
    face_first_ = codec::group_range(Group::Face).first;
    // The framing: the rest pose from below the pelvis to above the head.
    codec::BoneSet rest(sk_, sk_.rest);
    rest.to_global();
    const double top = tip(rest, head_).y, pelvis = rest.bone(0).position.y;
    const double span_mm = std::max(1.0, (top - pelvis) * 1.44);
    mm_per_px_ = span_mm / kHeight;
    top_mm_ = top + span_mm * 0.14;
    x0_mm_ = rest.bone(0).position.x;
    head_len_ = sk_.rest[head_].length;
  }

  // The header up to and with the people count; the frame count is a u32 at
  // frame_count_offset() (a stream writer patches it at the end).
  std::vector<std::uint8_t> header(std::uint32_t frames) const {
    const auto comps = components();
    std::vector<std::uint8_t> b;
    put_f32(b, 0.2f);
    put_u16(b, kWidth);
    put_u16(b, kHeight);
    put_u16(b, 0);
    put_u16(b, static_cast<std::uint16_t>(comps.size()));
    for (const Component& c : comps) {
      put_str(b, c.name);
      put_str(b, "XYZC");
      put_u16(b, static_cast<std::uint16_t>(c.points.size()));
      put_u16(b, static_cast<std::uint16_t>(c.limbs.size()));
      put_u16(b, 1);
      for (const auto& n : c.points) put_str(b, n);
      for (const auto& l : c.limbs) put_u16(b, l[0]), put_u16(b, l[1]);
      for (std::uint16_t v : c.colour) put_u16(b, v);
    }
    put_f32(b, static_cast<float>(rate_.fps()));
    put_u32(b, frames);
    put_u16(b, 1);  // people
    return b;
  }
  static std::size_t frame_count_offset(std::size_t header_size) { return header_size - 6; }

  // One frame: its points (appended to `data`) and their confidences (to `conf`).
  void frame(const codec::Frame& f, std::vector<std::uint8_t>& data, std::vector<std::uint8_t>& conf) const {
    const FramePoints fp = points_of(f);
    const glm::dvec3 hips = 0.5 * (fp.pose[23].p + fp.pose[24].p);
    const double face_z = face_centre_z(fp);
    auto image = [&](const Point& p, double z_origin) {
      if (p.conf <= 0) {
        for (int i = 0; i < 3; ++i) put_f32(data, 0.0f);
      } else {
        put_f32(data, static_cast<float>(kWidth / 2.0 + (p.p.x - x0_mm_) / mm_per_px_));
        put_f32(data, static_cast<float>((top_mm_ - p.p.y) / mm_per_px_));
        put_f32(data, static_cast<float>(-(p.p.z - z_origin) / mm_per_px_));
      }
      put_f32(conf, p.conf);
    };
    // Pose z from the hips (MediaPipe's origin), hands from their wrist, the face from its centre.
    for (const Point& p : fp.pose) image(p, hips.z);
    for (const Point& p : fp.face) image(p, face_z);
    for (const auto& h : fp.hand)
      for (const Point& p : h) image(p, h[0].p.z);
    // World landmarks: metres from the hips, x and y stored multiplied by the
    // canvas size as pose-format stores MediaPipe's (import.md §7).
    for (const Point& p : fp.pose) {
      const glm::dvec3 m = p.conf > 0 ? (p.p - hips) / 1000.0 : glm::dvec3(0.0);
      put_f32(data, static_cast<float>(m.x * kWidth));
      put_f32(data, static_cast<float>(-m.y * kHeight));
      put_f32(data, static_cast<float>(-m.z));
      put_f32(conf, p.conf);
    }
  }

 private:
  static glm::dvec3 tip(const codec::BoneSet& g, std::size_t b) {
    const codec::Bone& x = g.bone(b);
    return glm::dvec3(x.position) + glm::dvec3(x.y_axis) * static_cast<double>(x.length);
  }
  static glm::dvec3 joint(const codec::BoneSet& g, std::size_t b) { return glm::dvec3(g.bone(b).position); }

  static double face_centre_z(const FramePoints& fp) {
    double z = 0;
    int n = 0;
    for (const Point& p : fp.face)
      if (p.conf > 0) z += p.p.z, ++n;
    return n > 0 ? z / n : 0.0;
  }

  FramePoints points_of(const codec::Frame& f) const {
    FramePoints out;
    codec::BoneSet g(sk_, f.bones);
    g.to_global();
    const bool body = f.group_valid(Group::Body), face = f.group_valid(Group::Face);
    auto at = [](const glm::dvec3& p, bool valid, float c = 1.0f) { return Point{p, valid ? c : 0.0f}; };
    // The head's frame, for the points placed from its length.
    const codec::Bone& h = g.bone(head_);
    const glm::dmat3 hr(glm::dvec3(h.x_axis), glm::dvec3(h.y_axis), glm::dvec3(h.z_axis));
    const glm::dvec3 hp(h.position);
    auto on_head = [&](double x, double y, double z) { return hp + hr * (head_len_ * glm::dvec3(x, y, z)); };
    // A face point: captured when the face is, else where the rest face sits on the head.
    auto face_pt = [&](std::size_t k) {
      const std::size_t b = face_first_ + k;
      if (face) return at(joint(g, b), body);
      return at(hp + hr * glm::dvec3(sk_.rest[b].position), body, kDerived);
    };
    out.pose[0] = at(on_head(0, 0.35, 0.48), body, kDerived);
    // Face bones: 8-11 right eye (outer, inner, lids), 12-15 left eye, 2/3 mouth left/right.
    out.pose[1] = face_pt(13);
    out.pose[3] = face_pt(12);
    out.pose[2] = Point{0.5 * (out.pose[1].p + out.pose[3].p), out.pose[1].conf};
    out.pose[4] = face_pt(9);
    out.pose[6] = face_pt(8);
    out.pose[5] = Point{0.5 * (out.pose[4].p + out.pose[6].p), out.pose[4].conf};
    out.pose[7] = at(on_head(0.34, 0.45, -0.05), body, kDerived);
    out.pose[8] = at(on_head(-0.34, 0.45, -0.05), body, kDerived);
    out.pose[9] = face_pt(2);
    out.pose[10] = face_pt(3);
    for (int s = 0; s < 2; ++s) {
      const Group hand = s == 0 ? Group::LeftHand : Group::RightHand;
      const bool hv = f.group_valid(hand);
      out.pose[11 + s] = at(joint(g, upper_[s]), body);
      out.pose[13 + s] = at(joint(g, fore_[s]), body);
      out.pose[15 + s] = at(tip(g, fore_[s]), body);
      out.pose[17 + s] = at(tip(g, codec::finger_bone(hand, 4, 0)), body && hv);
      out.pose[19 + s] = at(tip(g, codec::finger_bone(hand, 1, 0)), body && hv);
      out.pose[21 + s] = at(tip(g, codec::finger_bone(hand, 0, 1)), body && hv);
      out.pose[23 + s] = at(joint(g, thigh_[s]), body);
      out.pose[25 + s] = at(joint(g, shin_[s]), body);
      out.pose[27 + s] = at(tip(g, shin_[s]), body);
      auto& hp_ = out.hand[static_cast<std::size_t>(s)];
      hp_[0] = at(joint(g, codec::wrist_bone(hand)), hv);
      for (int finger = 0; finger < 5; ++finger)
        for (int seg = 0; seg < 4; ++seg)
          hp_[static_cast<std::size_t>(1 + 4 * finger + seg)] =
              at(tip(g, codec::finger_bone(hand, finger, seg)), hv);
    }
    for (std::size_t k = 0; k < codec::kFaceBones; ++k)
      out.face[static_cast<std::size_t>(detail::face_mesh_index(k))] = at(joint(g, face_first_ + k), face);
    return out;
  }

  const codec::Skeleton sk_;  // a copy: a stream writer outlives the header it was made from
  const codec::FrameRate rate_;
  std::size_t upper_[2], fore_[2], thigh_[2], shin_[2], head_ = 0, face_first_ = 0;
  double mm_per_px_ = 1, top_mm_ = 0, x0_mm_ = 0, head_len_ = 220;
};

core::Result<void> check_exportable(const codec::Skeleton& skeleton, codec::FrameRate rate) {
  if (!rate.valid()) return core::Error(core::ErrorCode::InvalidArgument, "clip has no valid frame rate");
  if (skeleton.size() != codec::kBoneCount)
    return core::Error(core::ErrorCode::InvalidArgument, "clip does not use the 78-bone skeleton");
  return {};
}

}  // namespace

core::Result<std::vector<std::uint8_t>> format_pose(const codec::Clip& clip) {
  SIGNTS_RETURN_IF_ERROR(check_exportable(clip.skeleton, clip.rate));
  if (clip.frames.size() > UINT32_MAX)
    return core::Error(core::ErrorCode::InvalidArgument, "too many frames for a .pose file");
  for (const auto& f : clip.frames)
    if (f.bones.size() != clip.skeleton.size())
      return core::Error(core::ErrorCode::InvalidArgument, "frame bone count does not match the skeleton");
  const Exporter e(clip.skeleton, clip.rate);
  std::vector<std::uint8_t> bytes = e.header(static_cast<std::uint32_t>(clip.frames.size())), conf;
  for (const codec::Frame& f : clip.frames) e.frame(f, bytes, conf);
  bytes.insert(bytes.end(), conf.begin(), conf.end());
  return bytes;
}

core::Result<void> export_pose(const codec::Clip& clip, const std::string& path) {
  SIGNTS_ASSIGN_OR_RETURN(const auto bytes, format_pose(clip));
  return core::write_file_atomic(path, bytes);
}

// PoseStreamWriter: the points go to the file as the frames come, their
// confidences (which the format puts after every frame's points) to an
// anonymous temporary file; finish() appends them, writes the frame count
// into the header and commits.
struct PoseStreamWriter::Impl {
  Impl(const codec::Skeleton& s, codec::FrameRate r, core::AtomicFile f)
      : exporter(s, r), out(std::move(f)) {}
  Exporter exporter;
  core::AtomicFile out;
  std::FILE* conf = nullptr;
  std::size_t header_size = 0;
  std::uint64_t frames = 0;
  std::vector<std::uint8_t> data, conf_bytes;
  ~Impl() {
    if (conf != nullptr) std::fclose(conf);
  }
};

PoseStreamWriter::PoseStreamWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PoseStreamWriter::~PoseStreamWriter() = default;
PoseStreamWriter::PoseStreamWriter(PoseStreamWriter&&) noexcept = default;

core::Result<PoseStreamWriter> PoseStreamWriter::create(const std::string& path,
                                                        const codec::Skeleton& skeleton,
                                                        codec::FrameRate rate) {
  SIGNTS_RETURN_IF_ERROR(check_exportable(skeleton, rate));
  if (path == "-")
    return core::Error(core::ErrorCode::InvalidArgument,
                       "a .pose file is written with its frame count in front: give a file, not -");
  SIGNTS_ASSIGN_OR_RETURN(core::AtomicFile f, core::AtomicFile::create(path));
  auto impl = std::make_unique<Impl>(skeleton, rate, std::move(f));
  impl->conf = std::tmpfile();
  if (impl->conf == nullptr) {
    core::Error e(core::ErrorCode::Io,
                  std::string("no temporary file for the confidences: ") + std::strerror(errno));
    e.file = path;
    return e;
  }
  const std::vector<std::uint8_t> h = impl->exporter.header(0);
  impl->header_size = h.size();
  SIGNTS_RETURN_IF_ERROR(impl->out.write(h));
  return PoseStreamWriter(std::move(impl));
}

core::Result<void> PoseStreamWriter::add(const codec::Frame& f) {
  Impl& m = *impl_;
  if (f.bones.size() != codec::kBoneCount)
    return core::Error(core::ErrorCode::InvalidArgument, "frame bone count does not match the skeleton");
  if (m.frames >= UINT32_MAX)
    return core::Error(core::ErrorCode::InvalidArgument, "too many frames for a .pose file");
  m.data.clear();
  m.conf_bytes.clear();
  m.exporter.frame(f, m.data, m.conf_bytes);
  SIGNTS_RETURN_IF_ERROR(m.out.write(m.data));
  if (std::fwrite(m.conf_bytes.data(), 1, m.conf_bytes.size(), m.conf) != m.conf_bytes.size()) {
    core::Error e(core::ErrorCode::Io, "writing the confidences to a temporary file failed");
    e.file = m.out.path();
    return e;
  }
  ++m.frames;
  return {};
}

std::uint64_t PoseStreamWriter::frames() const { return impl_->frames; }

core::Result<void> PoseStreamWriter::finish() {
  Impl& m = *impl_;
  auto io = [&](const char* what) {
    core::Error e(core::ErrorCode::Io, std::string(what) + ": " + std::strerror(errno));
    e.os_errno = errno;
    e.file = m.out.path();
    return e;
  };
  std::rewind(m.conf);
  std::vector<std::uint8_t> block(1 << 16);
  for (std::size_t n; (n = std::fread(block.data(), 1, block.size(), m.conf)) > 0;)
    SIGNTS_RETURN_IF_ERROR(m.out.write(block.data(), n));
  if (std::ferror(m.conf)) return io("reading the confidences back failed");
  std::FILE* f = m.out.handle();
  std::vector<std::uint8_t> count;
  put_u32(count, static_cast<std::uint32_t>(m.frames));
  if (std::fflush(f) != 0 ||
      std::fseek(f, static_cast<long>(Exporter::frame_count_offset(m.header_size)), SEEK_SET) != 0 ||
      std::fwrite(count.data(), 1, count.size(), f) != count.size() || std::fseek(f, 0, SEEK_END) != 0)
    return io("writing the frame count failed");
  return m.out.commit();
}

}  // namespace signts::import
