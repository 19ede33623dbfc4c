// SPDX-License-Identifier: MIT
// Codec v4 decoder: v4_access_unit() of docs/format/v4.md §3, with the loss
// rule of §7 (a unit that depends on a missing one is not decoded; the last
// pose is held until the next key frame).
#include <array>
#include <cmath>

#include "signts/core/assert.hpp"
#include "v4_codec.hpp"
#include "v4_model.hpp"

namespace signts::codec::v4 {
namespace {
using core::Error;
using core::ErrorCode;
using core::Location;

Bone bone_from(Q q, float length, V3 p) {
  // Columns of the rotation matrix of q: the bone's X', Y', Z' axes.
  const float xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const float xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
  const float wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  Bone b;
  b.length = length;
  b.x_axis = {1.0f - 2.0f * (yy + zz), 2.0f * (xy + wz), 2.0f * (xz - wy)};
  b.y_axis = {2.0f * (xy - wz), 1.0f - 2.0f * (xx + zz), 2.0f * (yz + wx)};
  b.z_axis = {2.0f * (xz + wy), 2.0f * (yz - wx), 1.0f - 2.0f * (xx + yy)};
  b.position = {p.x, p.y, p.z};
  return b;
}

class V4Decoder final : public Decoder {
 public:
  V4Decoder(StreamHeader h, const V4Parameters& p) : Decoder(std::move(h)), model_(header_, p) {}
  core::Result<void> decode(core::ByteSpan au, std::vector<Frame>& out) override;
  std::size_t held_units() const override { return held_; }
  bool account_bits(BitAccount* account) override {
    account_ = account;
    return true;
  }

 private:
  core::Result<void> decode_frame(RangeDecoder& rc, bool key, Frame& f);
  enum class Fault : std::uint8_t { None, PositionCode, RotationCode, FaceFar, RootFar, HalfTurn };
  /// Fault::None, or why the unit is rejected (a plain value: no Result on the hot path).
  Fault decode_bone(RangeDecoder& rc, bool key, std::size_t b, bool group_moves, Frame& f);
  [[gnu::cold, gnu::noinline]] static Error fault_error(std::size_t b, Fault f);
  V3 header_position(std::size_t b) const {
    return {header_.positions[b].x, header_.positions[b].y, header_.positions[b].z};
  }
  Model model_;
  std::array<bool, kBoneCount> moved_{};
  std::array<int, kBoneCount> parent_ = [] {
    std::array<int, kBoneCount> p{};
    for (std::size_t b = 0; b < kBoneCount; ++b) p[b] = Skeleton::standard().bones[b].parent;
    return p;
  }();  // bone_moves of this unit (contexts of the children)
  Frame last_, work_;
  bool have_last_ = false;
  bool synced_ = false;
  std::size_t held_ = 0;  // held_units()
  std::uint32_t expected_seq_ = 0;
  BitAccount* account_ = nullptr;                // account_bits(): where the bits go
  std::array<double, kGroupCount> unit_bits_{};  // this unit's, while it decodes
};

Error at(ErrorCode c, std::string what) { return Error(c, std::move(what), Location::at_byte(0)); }
Error V4Decoder::fault_error(std::size_t b, Fault f) {
  const char* what = "";
  switch (f) {
    case Fault::None:
      break;
    case Fault::PositionCode:
      what = "position code too large";
      break;
    case Fault::RotationCode:
      what = "rotation code too large";
      break;
    case Fault::FaceFar:
      what = "face point more than 10 m from the head";
      break;
    case Fault::RootFar:
      return at(ErrorCode::BadValue, "root position more than 1 km from the origin");
    case Fault::HalfTurn:
      what = "rotation residual beyond a half turn";
      break;
  }
  return at(ErrorCode::BadValue, "bone " + std::to_string(b) + ": " + what);
}

core::Result<void> V4Decoder::decode(core::ByteSpan au, std::vector<Frame>& out) {
  RangeDecoder rc(au);
  if (rc.bad_start()) {
    synced_ = false;
    return at(ErrorCode::CorruptPrefixCode, "v4 access unit starts with an impossible range-coder value");
  }
  // v4_access_unit(): key_frame bp(1), frame_seq bp(6)    docs/format/v4.md §3.1
  const bool key = rc.decode_bypass(1) != 0;
  const std::uint32_t seq = rc.decode_bypass(kSeqBits);
  const bool follows = synced_ && seq == expected_seq_;
  expected_seq_ = (seq + 1) & ((1u << kSeqBits) - 1);
  if (!key && !follows) {  // depends on a unit this decoder does not have: hold (§7)
    synced_ = false;
    ++held_;
    if (have_last_) out.push_back(last_);
    if (account_) {
      account_->frame_bits += 8.0 * static_cast<double>(au.size());
      ++account_->units;
    }
    return {};
  }
  Frame& f = work_;  // decoded into a scratch frame: the held one stays intact on error
  f.bones.resize(kBoneCount);
  auto r = decode_frame(rc, key, f);
  // docs/format/v4.md §4.2: a valid unit is read to its end plus exactly 3 zero bytes.
  if (r && (rc.unread() != 0 || rc.overrun() < kTerminationZeros))
    r = Error(ErrorCode::BadCount,
              std::to_string(rc.unread() + kTerminationZeros - rc.overrun()) +
                  " bytes after the last symbol of the v4 access unit",
              Location::at_byte(au.size() - rc.unread()));
  if (r && rc.overrun() > kTerminationZeros)
    r = Error(ErrorCode::Truncated,
              "v4 access unit ends " + std::to_string(rc.overrun() - kTerminationZeros) +
                  " bytes before its last symbol",
              Location::at_byte(au.size()));
  if (!r) {
    synced_ = false;
    return r.error();
  }
  synced_ = true;
  if (account_) {
    double coded = 0;
    for (std::size_t g = 0; g < kGroupCount; ++g) {
      account_->group_bits[g] += unit_bits_[g];
      coded += unit_bits_[g];
    }
    account_->frame_bits += 8.0 * static_cast<double>(au.size()) - coded;
    ++account_->units;
  }
  std::swap(last_, work_);
  have_last_ = true;
  out.push_back(last_);
  return {};
}

core::Result<void> V4Decoder::decode_frame(RangeDecoder& rc, bool key, Frame& f) {
  if (key) model_.reset_key();
  model_.begin_frame();
  moved_.fill(false);
  unit_bits_.fill(0);
  Contexts& c = model_.contexts();
  const unsigned set = key ? 1 : 0;
  std::uint8_t valid = 0;
  for (unsigned g = 0; g < kGroupCount; ++g) {
    const unsigned prev = (model_.prev_valid() >> g) & 1u;
    valid = static_cast<std::uint8_t>(valid | (rc.decode(c.valid[g][prev]) << g));
  }
  model_.set_prev_valid(valid);
  f.valid = valid;
  const std::uint8_t coded = coded_groups(valid);
  std::uint8_t moves = 0;
  for (unsigned g = 0; g < kGroupCount; ++g) {
    if (((coded >> g) & 1u) == 0) continue;
    std::uint8_t& prev = model_.prev_group_moves(g);
    const double before = account_ ? rc.bits() : 0;
    prev = static_cast<std::uint8_t>(rc.decode(c.group_moves[set][g][prev]));
    moves = static_cast<std::uint8_t>(moves | (prev << g));
    if (account_) [[unlikely]]
      unit_bits_[g] += rc.bits() - before;
  }
  const Skeleton& skel = Skeleton::standard();
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const unsigned g = static_cast<unsigned>(skel.bones[b].group);
    if (((coded >> g) & 1u) == 0) {
      model_.interrupt(b);
      const Track& t = model_.track(b);
      f.bones[b] = bone_from(t.q1, header_.lengths[b], has_position(b) ? t.p1 : header_position(b));
      continue;
    }
    const double before = account_ ? rc.bits() : 0;
    if (const Fault bad = decode_bone(rc, key, b, ((moves >> g) & 1u) != 0, f); bad != Fault::None)
      return fault_error(b, bad);
    if (account_) [[unlikely]]
      unit_bits_[g] += rc.bits() - before;
  }
  return {};
}

// v4_bone(b)                                        docs/format/v4.md §3.2
V4Decoder::Fault V4Decoder::decode_bone(RangeDecoder& rc, bool key, std::size_t b, bool group_moves,
                                        Frame& f) {
  Contexts& c = model_.contexts();
  Track& t = model_.track(b);
  std::int32_t pcode[3] = {0, 0, 0}, rcode[3] = {0, 0, 0};
  bool moves = false;
  if (group_moves) {
    const int parent = parent_[b];
    const unsigned pm = parent < 0 ? 1u : (moved_[static_cast<std::size_t>(parent)] ? 1u : 0u);
    moves = rc.decode(c.bone_moves[key ? 1 : 0][key ? bone_class(b) : inter_index(b)][t.prev_moves][pm]) != 0;
    t.prev_moves = moves ? 1 : 0;
  }
  moved_[b] = moves;
  if (!moves) mark_still(t);
  unsigned before = 0;
  const bool face = is_face(b), positioned = has_position(b);
  if (moves && positioned)
    for (std::size_t k = 0; k < 3; ++k) {
      if (!read_residual(rc, c, key, b, 3 + k, t.prev_state[3 + k], pcode[k], before))
        return Fault::PositionCode;
      before |= pcode[k] != 0 ? 1u : 0u;
    }
  if (moves)
    for (std::size_t k = 0; k < 3; ++k) {
      if (!read_residual(rc, c, key, b, k, t.prev_state[k], rcode[k], before)) return Fault::RotationCode;
      before |= rcode[k] != 0 ? 1u : 0u;
    }
  V3 p = header_position(b);
  if (positioned) {
    p = model_.reconstruct_position(b, model_.predict_position(b, key), pcode);
    const float limit = face ? kMaxFacePositionMm : kMaxRootPositionMm;
    if (!(std::fabs(p.x) <= limit && std::fabs(p.y) <= limit && std::fabs(p.z) <= limit))
      return face ? Fault::FaceFar : Fault::RootFar;
  }
  Q q;
  if (!model_.reconstruct_rotation(b, key, model_.predict_rotation(b, key), rcode, q)) return Fault::HalfTurn;
  model_.commit(b, q, p);
  f.bones[b] = bone_from(q, header_.lengths[b], p);
  return Fault::None;
}
}  // namespace

core::Result<std::unique_ptr<Decoder>> make_decoder(const StreamHeader& header) {
  if (header.frames_per_au != 1)
    return Error(ErrorCode::BadValue, "v4 streams carry one frame per access unit");
  SIGNTS_ASSIGN_OR_RETURN(const V4Parameters p, v4_parameters(header));
  return std::unique_ptr<Decoder>(std::make_unique<V4Decoder>(header, p));
}

}  // namespace signts::codec::v4
