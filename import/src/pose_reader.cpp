// SPDX-License-Identifier: MIT
// .pose reader (sign-language-processing/pose-format, v0.0, v0.1, v0.2;
// docs/format/import.md §.pose). Little-endian. Every count is checked
// against the bytes left before anything is allocated.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "person_choice.hpp"
#include "signts/import/keypoints.hpp"

namespace signts::import {
namespace {

using core::ErrorCode;

// Little-endian reader with a sticky error (the core ByteReader is big-endian).
class LeReader {
 public:
  explicit LeReader(std::span<const std::uint8_t> d) : d_(d) {}
  std::uint16_t u16() { return static_cast<std::uint16_t>(take(2)); }
  std::int16_t i16() { return static_cast<std::int16_t>(u16()); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(take(4)); }
  float f32() { return std::bit_cast<float>(u32()); }
  bool str(std::string& out) {
    const std::size_t n = u16();
    if (error_ || n > remaining()) return fail();
    out.assign(reinterpret_cast<const char*>(d_.data() + pos_), n);
    pos_ += n;
    return true;
  }
  bool skip(std::size_t n) {
    if (error_ || n > remaining()) return fail();
    pos_ += n;
    return true;
  }
  std::size_t remaining() const { return error_ ? 0 : d_.size() - pos_; }
  std::size_t pos() const { return pos_; }
  bool error() const { return error_; }

 private:
  bool fail() {
    error_ = true;
    return false;
  }
  std::uint64_t take(std::size_t n) {
    if (error_ || n > remaining()) {
      fail();
      return 0;
    }
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= std::uint64_t{d_[pos_ + i]} << (8 * i);
    pos_ += n;
    return v;
  }
  std::span<const std::uint8_t> d_;
  std::size_t pos_ = 0;
  bool error_ = false;
};

core::Error at(ErrorCode code, std::size_t off, std::string detail) {
  return core::Error(code, std::move(detail), core::Location::at_byte(off));
}

core::Result<int> read_version(LeReader& r) {
  const float v = r.f32();
  if (r.error()) return at(ErrorCode::Truncated, 0, "file too short for a .pose header");
  if (!std::isfinite(v) || v < 0 || v > 100)
    return at(ErrorCode::BadMagic, 0, "not a .pose file (version field is not a small number)");
  const long milli = std::lround(static_cast<double>(v) * 1000.0);
  if (milli != 0 && milli != 100 && milli != 200)
    return at(
        ErrorCode::UnsupportedVersion, 0,
        ".pose version " + std::to_string(static_cast<double>(v)).substr(0, 5) + " (known: 0.0, 0.1, 0.2)");
  return static_cast<int>(milli / 100);
}

core::Result<void> read_component(LeReader& r, KeypointData& out) {
  const std::size_t start = r.pos();
  KeypointComponent c;
  if (!r.str(c.name) || !r.str(c.format))
    return at(ErrorCode::Truncated, start, "file ends inside a component header");
  if (c.format.size() < 3 || c.format.size() > 8)
    return at(ErrorCode::BadValue, start,
              "component '" + c.name + "' has format '" + c.format + "' (want e.g. XYC, XYZC)");
  const std::size_t counts_at = r.pos();
  const std::size_t n_points = r.u16(), n_limbs = r.u16(), n_colors = r.u16();
  if (r.error()) return at(ErrorCode::Truncated, counts_at, "file ends inside a component header");
  if (n_points * 2 > r.remaining())
    return at(ErrorCode::BadCount, counts_at,
              "component '" + c.name + "' claims " + std::to_string(n_points) +
                  " points, more than the bytes left");
  c.points.resize(n_points);
  for (auto& name : c.points)
    if (!r.str(name))
      return at(ErrorCode::Truncated, r.pos(), "file ends inside the point names of '" + c.name + "'");
  if (!r.skip(n_limbs * 4) || !r.skip(n_colors * 6))
    return at(ErrorCode::Truncated, r.pos(), "file ends inside the limbs or colours of '" + c.name + "'");
  c.first = out.point_count;
  out.point_count += n_points;
  out.dims = std::max(out.dims, c.format.size() - 1);
  out.components.push_back(std::move(c));
  return {};
}

core::Result<void> read_header(LeReader& r, KeypointData& out) {
  out.width = r.u16();
  out.height = r.u16();
  out.depth = r.u16();
  const std::size_t n_at = r.pos();
  const std::size_t n = r.u16();
  if (r.error()) return at(ErrorCode::Truncated, r.pos(), "file ends inside the header");
  if (n == 0 || n > 64 || n * 10 > r.remaining())
    return at(ErrorCode::BadCount, n_at, std::to_string(n) + " components (want 1..64 that fit the file)");
  out.dims = 2;
  for (std::size_t i = 0; i < n; ++i) SIGNTS_RETURN_IF_ERROR(read_component(r, out));
  if (out.point_count == 0 || out.point_count > 100000)
    return at(ErrorCode::BadCount, n_at,
              "components hold " + std::to_string(out.point_count) + " points (want 1..100000)");
  return {};
}

void store(Keypoint& k, std::size_t dim, float v) {
  if (dim == 0)
    k.x = v;
  else if (dim == 1)
    k.y = v;
  else if (dim == 2)
    k.z = v;
}

core::Result<void> read_frames_v0(LeReader& r, KeypointData& out, std::size_t n_frames) {
  std::size_t person_bytes = 2;
  for (const auto& c : out.components) person_bytes += c.points.size() * c.format.size() * 4;
  const std::size_t P = out.point_count;
  std::vector<Keypoint> all;  // this frame's people, each in out's point order
  // The count is a u16 (more frames wrap it, as in v0.1): frames go on to the
  // end of the data, and their number must agree with it modulo 65536. Extra
  // data after the declared frames was dropped in silence.
  const std::size_t data_at = r.pos();
  std::size_t f = 0;
  for (; f < n_frames || r.remaining() > 0; ++f) {
    const std::size_t at_frame = r.pos();
    const std::size_t people = r.u16();
    if (r.error())
      return at(ErrorCode::Truncated, at_frame,
                "file ends before frame " + std::to_string(f) + " of " + std::to_string(n_frames));
    if (people * person_bytes > r.remaining())
      return at(ErrorCode::Truncated, at_frame,
                "frame " + std::to_string(f) + " claims " + std::to_string(people) +
                    " people, more than the bytes left");
    all.assign(people * P, Keypoint{});
    for (std::size_t p = 0; p < people; ++p) {
      (void)r.i16();
      for (const auto& c : out.components)
        for (std::size_t i = 0; i < c.points.size(); ++i) {
          Keypoint& k = all[p * P + c.first + i];
          const std::size_t dims = c.format.size() - 1;
          for (std::size_t d = 0; d < dims; ++d) store(k, d, r.f32());
          k.confidence = r.f32();
        }
    }
    // Several people: the signer, the person nearest the one taken before
    // (detail::choose_person, as v0.1/v0.2) by the first component's points.
    std::size_t chosen = 0;
    if (people > 1 && !out.components.empty()) {
      const KeypointComponent& body = out.components.front();
      std::vector<detail::BodyPoints> bodies;
      for (std::size_t p = 0; p < people; ++p)
        bodies.push_back(detail::BodyPoints::of(&all[p * P + body.first], body.points.size()));
      chosen = detail::choose_person(bodies, detail::last_center(out, f, body));
    }
    const std::size_t base = out.points.size();
    out.points.resize(base + P);  // a frame with nobody stays all-missing
    if (people > 0)
      std::copy_n(all.begin() + static_cast<std::ptrdiff_t>(chosen * P), P,
                  out.points.begin() + static_cast<std::ptrdiff_t>(base));
  }
  if (f != n_frames && (f - n_frames) % 65536 != 0)
    return at(ErrorCode::BadCount, data_at,
              "the header says " + std::to_string(n_frames) + " frames, the data holds " + std::to_string(f));
  return {};
}

core::Result<void> read_frames_v1(LeReader& r, KeypointData& out, std::size_t declared, bool v2) {
  const std::size_t people_at = r.pos();
  const std::size_t people = r.u16();
  if (r.error()) return at(ErrorCode::Truncated, people_at, "file ends before the people count");
  const std::size_t P = out.point_count, D = out.dims;
  if (people == 0) {  // the declared frames, each without anyone (refused as such, import.md §9)
    if (r.remaining() != 0)
      return at(ErrorCode::BadCount, people_at,
                "0 people but " + std::to_string(r.remaining()) + " bytes of data");
    if (declared > (std::size_t{1} << 24) / std::max<std::size_t>(P, 1))
      return at(ErrorCode::BadCount, people_at, std::to_string(declared) + " frames of 0 people: too many");
    out.points.resize(declared * P);
    return {};
  }
  const std::size_t frame_bytes = people * P * (D + 1) * 4;
  const std::size_t F = r.remaining() / frame_bytes;
  const std::size_t expect =
      v2 ? declared : (F & ~std::size_t{0xFFFF}) | declared;  // v0.1 n_frames is uint16 and wraps
  if (r.remaining() % frame_bytes != 0 || F != expect)
    return at(ErrorCode::Truncated, r.pos() + F * frame_bytes,
              "data holds " + std::to_string(r.remaining()) + " bytes, not the " + std::to_string(declared) +
                  " frames × " + std::to_string(frame_bytes) + " bytes the header implies");
  out.points.resize(F * P);
  if (people == 1) {
    for (std::size_t f = 0; f < F; ++f)
      for (std::size_t i = 0; i < P; ++i)
        for (std::size_t d = 0; d < D; ++d) store(out.points[f * P + i], d, r.f32());
    for (std::size_t f = 0; f < F; ++f)
      for (std::size_t i = 0; i < P; ++i) out.points[f * P + i].confidence = r.f32();
    return {};
  }
  // Several people (OpenPose through pose-format: in the order found, which
  // changes from frame to frame): every person's points, then in each frame
  // the signer, the person nearest the one taken before (detail::choose_person)
  // by the first component's points.
  std::vector<Keypoint> all(F * people * P);
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t p = 0; p < people; ++p)
      for (std::size_t i = 0; i < P; ++i)
        for (std::size_t d = 0; d < D; ++d) store(all[(f * people + p) * P + i], d, r.f32());
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t p = 0; p < people; ++p)
      for (std::size_t i = 0; i < P; ++i) all[(f * people + p) * P + i].confidence = r.f32();
  const KeypointComponent& body = out.components.front();
  for (std::size_t f = 0; f < F; ++f) {
    std::vector<detail::BodyPoints> bodies;
    for (std::size_t p = 0; p < people; ++p)
      bodies.push_back(detail::BodyPoints::of(&all[(f * people + p) * P + body.first], body.points.size()));
    const std::size_t chosen = detail::choose_person(bodies, detail::last_center(out, f, body));
    std::copy_n(all.begin() + static_cast<std::ptrdiff_t>((f * people + chosen) * P), P,
                out.points.begin() + static_cast<std::ptrdiff_t>(f * P));
  }
  return {};
}

void sanitize(KeypointData& out) {
  for (auto& k : out.points) {
    const bool finite =
        std::isfinite(k.x) && std::isfinite(k.y) && std::isfinite(k.z) && std::isfinite(k.confidence);
    if (!finite || k.confidence < 0) k = Keypoint{};  // garbage is treated as missing
  }
}

}  // namespace

const KeypointComponent* KeypointData::find(std::string_view component) const {
  for (const auto& c : components)
    if (c.name == component) return &c;
  return nullptr;
}

core::Result<KeypointData> parse_pose(std::span<const std::uint8_t> bytes) {
  LeReader r(bytes);
  SIGNTS_ASSIGN_OR_RETURN(const int version, read_version(r));
  KeypointData out;
  out.format = "pose v0." + std::to_string(version);
  SIGNTS_RETURN_IF_ERROR(read_header(r, out));
  const std::size_t body_at = r.pos();
  if (version == 2) {
    out.fps = r.f32();
    const std::size_t n_frames = r.u32();
    if (r.error()) return at(ErrorCode::Truncated, body_at, "file ends inside the body header");
    SIGNTS_RETURN_IF_ERROR(read_frames_v1(r, out, n_frames, true));
  } else {
    out.fps = r.u16();
    const std::size_t n_frames = r.u16();
    if (r.error()) return at(ErrorCode::Truncated, body_at, "file ends inside the body header");
    if (version == 1)
      SIGNTS_RETURN_IF_ERROR(read_frames_v1(r, out, n_frames, false));
    else if (n_frames * out.point_count > 64 * bytes.size())
      return at(ErrorCode::BadCount, body_at + 2, std::to_string(n_frames) + " frames cannot fit the file");
    else
      SIGNTS_RETURN_IF_ERROR(read_frames_v0(r, out, n_frames));
  }
  if (!std::isfinite(out.fps) || out.fps < 0 || out.fps > 1000)
    return at(ErrorCode::BadValue, body_at, "frame rate out of range");
  sanitize(out);
  return out;
}

}  // namespace signts::import
