// SPDX-License-Identifier: MIT
// BAF reader and writer. The grammar is docs/format/baf.md; each parse_*
// function below reads one line kind of that grammar.
#include "signts/codec/baf.hpp"

#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "signts/codec/version.hpp"
#include "signts/core/file.hpp"

namespace signts::codec {
namespace {

using core::Error;
using core::ErrorCode;
using core::Location;

struct Token {
  std::string_view text;
  std::uint32_t column;  // 1-based
};

/// Splits text into lines and lines into whitespace-separated tokens,
/// remembering line and column numbers for errors. '#' starts a comment.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}

  /// Next non-empty line; false at end of input.
  bool next() {
    while (pos_ < text_.size() || (pos_ == text_.size() && !ended_)) {
      if (pos_ == text_.size()) {
        ended_ = true;
        break;
      }
      std::size_t end = text_.find('\n', pos_);
      if (end == std::string_view::npos) end = text_.size();
      std::string_view line = text_.substr(pos_, end - pos_);
      pos_ = end + (end < text_.size() ? 1 : 0);
      if (end == text_.size()) ended_ = true;
      ++line_no_;
      tokenize(line);
      if (!tokens_.empty()) return true;
    }
    tokens_.clear();
    return false;
  }
  const std::vector<Token>& tokens() const { return tokens_; }
  std::uint32_t line() const { return line_no_; }
  std::string_view rest_from(std::size_t token_index) const {
    if (token_index >= tokens_.size()) return {};
    const char* b = tokens_[token_index].text.data();
    const char* e = tokens_.back().text.data() + tokens_.back().text.size();
    return {b, static_cast<std::size_t>(e - b)};
  }
  Error error_at(std::size_t token_index, const std::string& what) const {
    const std::uint32_t col = token_index < tokens_.size() ? tokens_[token_index].column : end_column_;
    return Error(ErrorCode::Syntax, what, Location::at_line(line_no_, col));
  }

 private:
  void tokenize(std::string_view line) {
    tokens_.clear();
    std::size_t i = 0;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i >= line.size() || line[i] == '#') break;
      const std::size_t s = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      tokens_.push_back({line.substr(s, i - s), static_cast<std::uint32_t>(s + 1)});
    }
    end_column_ = static_cast<std::uint32_t>(line.size() + 1);
  }
  std::string_view text_;
  std::size_t pos_ = 0;
  bool ended_ = false;
  std::uint32_t line_no_ = 0;
  std::uint32_t end_column_ = 1;
  std::vector<Token> tokens_;
};

// The first 40 bytes of a token, quoted, with every byte outside printable
// ASCII as \xHH: a binary file's bytes must not reach a terminal (escape
// sequences) or a Python message (not UTF-8, the message came out empty).
std::string quoted(std::string_view s) {
  std::string out = "'";
  for (const char ch : s.substr(0, 40)) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7F && c != '\\') {
      out += static_cast<char>(c);
    } else {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out + "'";
}

core::Result<float> parse_float(const LineReader& r, std::size_t i) {
  if (i >= r.tokens().size()) return r.error_at(i, "expected a number, found end of line");
  const auto t = r.tokens()[i].text;
  float v = 0;
  const auto res = std::from_chars(t.data(), t.data() + t.size(), v);
  if (res.ec != std::errc() || res.ptr != t.data() + t.size() || !std::isfinite(v))
    return r.error_at(i, "expected a finite number, found " + quoted(t));
  return v;
}

core::Result<std::uint32_t> parse_uint(const LineReader& r, std::size_t i, const char* what) {
  if (i >= r.tokens().size()) return r.error_at(i, std::string("expected ") + what + ", found end of line");
  const auto t = r.tokens()[i].text;
  std::uint32_t v = 0;
  const auto res = std::from_chars(t.data(), t.data() + t.size(), v);
  if (res.ec != std::errc() || res.ptr != t.data() + t.size())
    return r.error_at(i, std::string("expected ") + what + ", found " + quoted(t));
  return v;
}

core::Result<void> expect_keyword(LineReader& r, std::string_view kw, std::size_t ntokens) {
  if (!r.next())
    return Error(ErrorCode::Truncated, "file ends before '" + std::string(kw) + "' line",
                 Location::at_line(r.line() + 1, 1));
  if (r.tokens()[0].text != kw)
    return r.error_at(0, "expected '" + std::string(kw) + "', found " + quoted(r.tokens()[0].text));
  if (ntokens != 0 && r.tokens().size() != ntokens)
    return r.error_at(std::min(ntokens, r.tokens().size()),
                      "'" + std::string(kw) + "' line takes " + std::to_string(ntokens - 1) + " values");
  return {};
}

core::Result<void> parse_magic(LineReader& r) {
  if (!r.next()) return Error(ErrorCode::Truncated, "empty file, expected 'BAF 1'", Location::at_line(1, 1));
  if (r.tokens()[0].text != "BAF")
    return Error(ErrorCode::BadMagic, "not a BAF file: expected 'BAF', found " + quoted(r.tokens()[0].text),
                 Location::at_line(r.line(), r.tokens()[0].column));
  SIGNTS_ASSIGN_OR_RETURN(auto version, parse_uint(r, 1, "the format version"));
  if (version != kBafFormatVersion) {
    auto e = r.error_at(1, "unsupported BAF version " + std::to_string(version) + " (this reader knows 1)");
    e.code = ErrorCode::UnsupportedVersion;
    return e;
  }
  return {};
}

core::Result<FrameRate> parse_fps(LineReader& r) {
  SIGNTS_RETURN_IF_ERROR(expect_keyword(r, "fps", 2));
  const auto t = r.tokens()[1].text;
  FrameRate fr{0, 1};
  const auto slash = t.find('/');
  const auto num = t.substr(0, slash);
  auto res = std::from_chars(num.data(), num.data() + num.size(), fr.num);
  bool ok = res.ec == std::errc() && res.ptr == num.data() + num.size();
  if (ok && slash != std::string_view::npos) {
    const auto den = t.substr(slash + 1);
    res = std::from_chars(den.data(), den.data() + den.size(), fr.den);
    ok = res.ec == std::errc() && res.ptr == den.data() + den.size();
  }
  if (!ok || !fr.valid() || fr.fps() > 1000)
    return r.error_at(1, "expected a frame rate like 25 or 30000/1001, found " + quoted(t));
  return fr;
}

core::Result<Group> parse_group(const LineReader& r, std::size_t i) {
  if (i < r.tokens().size())
    for (std::size_t g = 0; g < kGroupCount; ++g)
      if (r.tokens()[i].text == group_name(static_cast<Group>(g))) return static_cast<Group>(g);
  return r.error_at(i, "expected a group (body, face, left_hand, right_hand)");
}

core::Result<void> parse_skeleton(LineReader& r, Skeleton& s) {
  SIGNTS_RETURN_IF_ERROR(expect_keyword(r, "skeleton", 3));
  s.name = std::string(r.tokens()[1].text);
  SIGNTS_ASSIGN_OR_RETURN(auto count, parse_uint(r, 2, "the bone count"));
  if (count != kBoneCount) {
    auto e = r.error_at(2, "skeleton has " + std::to_string(count) + " bones, expected 78");
    e.code = ErrorCode::BadCount;
    return e;
  }
  s.bones.assign(count, {});
  s.rest.assign(count, {});
  for (std::uint32_t b = 0; b < count; ++b) {
    SIGNTS_RETURN_IF_ERROR(expect_keyword(r, "bone", 5));
    SIGNTS_ASSIGN_OR_RETURN(auto index, parse_uint(r, 1, "the bone index"));
    if (index != b) return r.error_at(1, "expected bone index " + std::to_string(b));
    s.bones[b].name = std::string(r.tokens()[2].text);
    const auto pt = r.tokens()[3].text;
    if (pt == "-") {
      s.bones[b].parent = kNoParent;
    } else {
      SIGNTS_ASSIGN_OR_RETURN(auto parent, parse_uint(r, 3, "a parent index or '-'"));
      if (parent >= b) return r.error_at(3, "parent index must be lower than the bone's own index");
      s.bones[b].parent = static_cast<int>(parent);
    }
    SIGNTS_ASSIGN_OR_RETURN(s.bones[b].group, parse_group(r, 4));
  }
  return {};
}

core::Result<Bone> parse_bone_values(const LineReader& r, std::size_t first) {
  if (r.tokens().size() != first + kBoneParams)
    return r.error_at(std::min(r.tokens().size(), first + kBoneParams),
                      "expected 13 numbers (length, X' axis, Y' axis, Z' axis, position), found " +
                          std::to_string(r.tokens().size() - first));
  float v[kBoneParams];
  for (std::size_t i = 0; i < kBoneParams; ++i) {
    SIGNTS_ASSIGN_OR_RETURN(v[i], parse_float(r, first + i));
  }
  // The axes are a rotation: unit vectors at right angles, within 10 % (a
  // writer's rounding passes; a zero, scaled or sheared axis does not, since
  // every codec would read it as some other rotation and eval blame the codec).
  // A length is not negative.
  if (v[0] < 0) return r.error_at(first, "a bone length cannot be negative");
  static constexpr const char* kAxis[3] = {"X'", "Y'", "Z'"};
  for (int a = 0; a < 3; ++a) {
    const float* x = v + 1 + 3 * a;
    const float n2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    if (!(n2 > 0.81f && n2 < 1.21f)) {
      char what[96];
      std::snprintf(what, sizeof what, "the %s axis has length %.3g: the axes must be unit vectors", kAxis[a],
                    static_cast<double>(std::sqrt(n2)));
      return r.error_at(first + 1 + 3 * static_cast<std::size_t>(a), what);
    }
  }
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b) {
      const float* x = v + 1 + 3 * a;
      const float* y = v + 1 + 3 * b;
      if (std::fabs(x[0] * y[0] + x[1] * y[1] + x[2] * y[2]) > 0.1f)
        return r.error_at(first + 1 + 3 * static_cast<std::size_t>(b),
                          std::string("the ") + kAxis[a] + " and " + kAxis[b] +
                              " axes are not at right angles: the axes must be a rotation");
    }
  return Bone{v[0], {v[1], v[2], v[3]}, {v[4], v[5], v[6]}, {v[7], v[8], v[9]}, {v[10], v[11], v[12]}};
}

core::Result<void> parse_rest(LineReader& r, Skeleton& s) {
  for (std::size_t b = 0; b < s.bones.size(); ++b) {
    SIGNTS_RETURN_IF_ERROR(expect_keyword(r, "rest", 0));
    SIGNTS_ASSIGN_OR_RETURN(auto index, parse_uint(r, 1, "the bone index"));
    if (index != b) return r.error_at(1, "expected rest index " + std::to_string(b));
    SIGNTS_ASSIGN_OR_RETURN(s.rest[b], parse_bone_values(r, 2));
  }
  return {};
}

core::Result<std::uint8_t> parse_valid_flags(const LineReader& r, std::size_t i) {
  static constexpr char kLetters[kGroupCount] = {'B', 'F', 'L', 'R'};
  if (i >= r.tokens().size() || r.tokens()[i].text.size() != kGroupCount)
    return r.error_at(i, "expected validity flags like BFLR or B--R");
  std::uint8_t flags = 0;
  for (std::size_t g = 0; g < kGroupCount; ++g) {
    const char c = r.tokens()[i].text[g];
    if (c == kLetters[g])
      flags = static_cast<std::uint8_t>(flags | (1u << g));
    else if (c != '-')
      return r.error_at(
          i, std::string("validity flag ") + std::to_string(g + 1) + " must be '" + kLetters[g] + "' or '-'");
  }
  return flags;
}

core::Result<void> parse_frames(LineReader& r, Clip& clip) {
  while (r.next()) {
    if (r.tokens()[0].text != "frame")
      return r.error_at(0, "expected 'frame', found " + quoted(r.tokens()[0].text));
    if (r.tokens().size() != 3 && r.tokens().size() != 4)
      return r.error_at(std::min<std::size_t>(r.tokens().size(), 4),
                        "'frame' line takes an index, validity flags and an optional PTS");
    SIGNTS_ASSIGN_OR_RETURN(auto index, parse_uint(r, 1, "the frame index"));
    if (index != clip.frames.size())
      return r.error_at(1, "expected frame index " + std::to_string(clip.frames.size()));
    Frame f;
    SIGNTS_ASSIGN_OR_RETURN(f.valid, parse_valid_flags(r, 2));
    if (r.tokens().size() == 4) {
      const auto t = r.tokens()[3].text;
      std::int64_t pts = 0;
      const auto res = std::from_chars(t.data(), t.data() + t.size(), pts);
      if (res.ec != std::errc() || res.ptr != t.data() + t.size() || pts < 0)
        return r.error_at(3, "expected a PTS (90 kHz ticks, >= 0), found " + quoted(t));
      f.pts_90k = pts;
    }
    f.bones.resize(clip.skeleton.bones.size());
    for (auto& bone : f.bones) {
      if (!r.next())
        return Error(ErrorCode::Truncated, "file ends inside frame " + std::to_string(index),
                     Location::at_line(r.line() + 1, 1));
      SIGNTS_ASSIGN_OR_RETURN(bone, parse_bone_values(r, 0));
    }
    clip.frames.push_back(std::move(f));
  }
  return {};
}

std::string fmt(float v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, res.ptr);
}

void append_bone(std::string& out, const Bone& b) {
  const float v[kBoneParams] = {b.length,     b.x_axis.x,   b.x_axis.y,  b.x_axis.z, b.y_axis.x,
                                b.y_axis.y,   b.y_axis.z,   b.z_axis.x,  b.z_axis.y, b.z_axis.z,
                                b.position.x, b.position.y, b.position.z};
  for (std::size_t i = 0; i < kBoneParams; ++i) {
    if (i) out += ' ';
    out += fmt(v[i]);
  }
  out += '\n';
}

}  // namespace

core::Result<Clip> parse_baf(std::string_view text) {
  LineReader r(text);
  Clip clip;
  clip.meta.clear();
  SIGNTS_RETURN_IF_ERROR(parse_magic(r));
  SIGNTS_ASSIGN_OR_RETURN(clip.rate, parse_fps(r));
  SIGNTS_RETURN_IF_ERROR(parse_skeleton(r, clip.skeleton));
  SIGNTS_RETURN_IF_ERROR(parse_rest(r, clip.skeleton));
  while (true) {
    if (!r.next())
      return Error(ErrorCode::Truncated, "file ends before 'end_header'", Location::at_line(r.line() + 1, 1));
    const auto kw = r.tokens()[0].text;
    if (kw == "end_header") break;
    if (kw != "meta" || r.tokens().size() < 2)
      return r.error_at(0, "expected 'meta KEY VALUE' or 'end_header'");
    clip.meta.emplace_back(std::string(r.tokens()[1].text), std::string(r.rest_from(2)));
  }
  SIGNTS_RETURN_IF_ERROR(parse_frames(r, clip));
  return clip;
}

core::Result<Clip> read_baf(const std::string& path) {
  auto text = core::read_text_file(path);
  if (!text) return text.error();
  auto clip = parse_baf(*text);
  if (!clip) return clip.error().in_file(path);
  return clip;
}

bool looks_like_baf(std::string_view head) {
  return head.substr(0, 4) == "BAF " || head.substr(0, 4) == "BAF\t";
}

std::string baf_header(const Clip& clip) {
  std::string out = "BAF " + std::to_string(kBafFormatVersion) + "\n";
  out += "fps " + std::to_string(clip.rate.num) + "/" + std::to_string(clip.rate.den) + "\n";
  const Skeleton& s = clip.skeleton;
  out += "skeleton " + s.name + " " + std::to_string(s.bones.size()) + "\n";
  for (std::size_t b = 0; b < s.bones.size(); ++b) {
    const auto& info = s.bones[b];
    out += "bone " + std::to_string(b) + " " + info.name + " " +
           (info.parent == kNoParent ? std::string("-") : std::to_string(info.parent)) + " " +
           std::string(group_name(info.group)) + "\n";
  }
  for (std::size_t b = 0; b < s.rest.size(); ++b) {
    out += "rest " + std::to_string(b) + " ";
    append_bone(out, s.rest[b]);
  }
  for (const auto& [k, v] : clip.meta) out += "meta " + k + " " + v + "\n";
  out += "end_header\n";
  return out;
}

std::string baf_frame(std::size_t index, const Frame& frame) {
  static constexpr char kLetters[kGroupCount] = {'B', 'F', 'L', 'R'};
  std::string out = "frame " + std::to_string(index) + " ";
  for (std::size_t g = 0; g < kGroupCount; ++g) out += ((frame.valid >> g) & 1u) ? kLetters[g] : '-';
  if (frame.pts_90k) out += " " + std::to_string(*frame.pts_90k);
  out += '\n';
  for (const auto& b : frame.bones) append_bone(out, b);
  return out;
}

std::string format_baf(const Clip& clip) {
  std::string out = baf_header(clip);
  for (std::size_t i = 0; i < clip.frames.size(); ++i) out += baf_frame(i, clip.frames[i]);
  return out;
}

core::Result<void> write_baf(const std::string& path, const Clip& clip) {
  SIGNTS_ASSIGN_OR_RETURN(auto f, core::AtomicFile::create(path));
  SIGNTS_RETURN_IF_ERROR(f.write(baf_header(clip)));
  for (std::size_t i = 0; i < clip.frames.size(); ++i)
    SIGNTS_RETURN_IF_ERROR(f.write(baf_frame(i, clip.frames[i])));
  return f.commit();
}

}  // namespace signts::codec
