// SPDX-License-Identifier: MIT
// The Python module `signts`: a thin layer over the public headers. Errors
// become signts.Error carrying the same located message as the CLI.
#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "signts/codec/baf.hpp"
#include "signts/codec/bone_set.hpp"
#include "signts/codec/clip.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/encode_warnings.hpp"
#include "signts/codec/evaluate.hpp"
#include "signts/codec/generator.hpp"
#include "signts/codec/rotation.hpp"
#include "signts/codec/stream.hpp"
#include "signts/codec/stream_decoder.hpp"
#include "signts/codec/v2_tables.hpp"
#include "signts/codec/v4_params.hpp"
#include "signts/codec/version.hpp"
#include "signts/core/file.hpp"
#include "signts/import/bvh.hpp"
#include "signts/import/clip_filters.hpp"
#include "signts/import/importer.hpp"
#include "signts/import/pose_export.hpp"
#include "signts/ts/bitrate.hpp"
#include "signts/ts/carriage.hpp"
#include "signts/ts/demux.hpp"
#include "signts/ts/mux.hpp"
#include "signts/ts/packet_reader.hpp"

namespace py = pybind11;
namespace codec = signts::codec;
namespace core = signts::core;
namespace ts = signts::ts;

namespace {

// Raised as signts.FileError (an Io error: an OSError with errno and
// filename; signts.MissingFileError, a FileNotFoundError, for ENOENT) or
// signts.DataError (the rest: a ValueError), both signts.Error; the message
// is core::Error::message() (with the file), the place in attributes.
struct SigntsError : std::runtime_error {
  core::Error error;
  explicit SigntsError(core::Error e) : std::runtime_error(e.message()), error(std::move(e)) {}
};

[[noreturn]] void raise(const core::Error& e, const std::string& path = {}) {
  throw SigntsError(path.empty() ? e : e.in_file(path));
}
[[noreturn]] void bad_argument(const std::string& what) {
  throw SigntsError(core::Error(core::ErrorCode::InvalidArgument, what));
}

// The exception classes and the warning category, made at import (they live
// as long as the module: never freed).
PyObject* g_error = nullptr;
PyObject* g_file_error = nullptr;
PyObject* g_missing_file_error = nullptr;
PyObject* g_data_error = nullptr;
PyObject* g_warning = nullptr;

void set_error(const SigntsError& x) {
  const core::Error& e = x.error;
  PyObject* cls = e.code != core::ErrorCode::Io ? g_data_error
                  : e.os_errno == ENOENT        ? g_missing_file_error
                                                : g_file_error;
  py::object exc = py::reinterpret_borrow<py::object>(cls)(x.what());
  const auto or_none = [](bool set, auto v) { return set ? py::cast(v) : py::object(py::none()); };
  exc.attr("filename") = or_none(!e.file.empty(), e.file);
  exc.attr("code") = std::string(core::to_string(e.code));
  exc.attr("line") = or_none(e.where.line != 0, e.where.line);
  exc.attr("column") = or_none(e.where.column != 0, e.where.column);
  exc.attr("byte_offset") = or_none(e.where.byte_offset != core::Location::kUnset, e.where.byte_offset);
  exc.attr("packet_index") = or_none(e.where.packet_index != core::Location::kUnset, e.where.packet_index);
  if (e.code == core::ErrorCode::Io) {
    exc.attr("errno") = or_none(e.os_errno != 0, e.os_errno);
    exc.attr("strerror") = or_none(e.os_errno != 0, std::string(std::strerror(e.os_errno)));
  }
  PyErr_SetObject(cls, exc.ptr());
}

// Each line as a signts.Warning (warnings.warn: shown once per place by
// default, filterable, an error under -W error).
void warn_all(const std::vector<std::string>& lines) {
  for (const std::string& w : lines)
    if (!w.empty() && PyErr_WarnEx(g_warning, w.c_str(), 1) < 0) throw py::error_already_set();
}
template <class T>
T take(core::Result<T> r, const std::string& path = {}) {
  if (!r) raise(r.error(), path);
  return std::move(*r);
}
void check(core::Result<void> r, const std::string& path = {}) {
  if (!r) raise(r.error(), path);
}

codec::CodecId codec_id(const std::string& name) {
  const auto id = codec::parse_codec_id(name);
  if (!id) bad_argument("unknown codec '" + name + "' (signts.codecs() lists them)");
  return *id;
}

// Every codec the library knows, asked of the library itself (ids are a u8).
std::vector<std::string> codec_names() {
  std::vector<std::string> names;
  for (int i = 1; i < 256; ++i) {
    const std::string name = codec::codec_name(static_cast<codec::CodecId>(i));
    if (codec::parse_codec_id(name)) names.push_back(name);
  }
  return names;
}

const char* group_label(std::size_t g) {
  static const char* const kNames[] = {"body", "face", "left_hand", "right_hand"};
  return kNames[g];
}

glm::quat bone_quat(const codec::Bone& b) {
  return codec::quat_from_matrix(glm::mat3(b.x_axis, b.y_axis, b.z_axis));
}

// Global (object space) or local bones of every frame, by value.
std::vector<codec::Bone> frame_bones(const codec::Clip& clip, const codec::Frame& f, bool global) {
  if (!global) return f.bones;
  codec::BoneSet set(clip.skeleton, f.bones);
  set.to_global();
  return {set.bones().begin(), set.bones().end()};
}

bool is_global(const std::string& space) {
  if (space == "global" || space == "object") return true;
  if (space == "local") return false;
  bad_argument("space must be 'global' or 'local', not '" + space + "'");
}

py::array_t<float> positions(const codec::Clip& clip, const std::string& space) {
  const bool global = is_global(space);
  const auto n = static_cast<py::ssize_t>(clip.frames.size());
  const auto bones = static_cast<py::ssize_t>(clip.skeleton.size());
  py::array_t<float> out({n, bones, py::ssize_t{3}});
  auto a = out.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto b = frame_bones(clip, clip.frames[static_cast<std::size_t>(i)], global);
    for (py::ssize_t k = 0; k < bones; ++k)
      for (py::ssize_t c = 0; c < 3; ++c) a(i, k, c) = b[static_cast<std::size_t>(k)].position[c];
  }
  return out;
}

py::array_t<float> quaternions(const codec::Clip& clip, const std::string& space) {
  const bool global = is_global(space);
  const auto n = static_cast<py::ssize_t>(clip.frames.size());
  const auto bones = static_cast<py::ssize_t>(clip.skeleton.size());
  py::array_t<float> out({n, bones, py::ssize_t{4}});
  auto a = out.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto b = frame_bones(clip, clip.frames[static_cast<std::size_t>(i)], global);
    for (py::ssize_t k = 0; k < bones; ++k) {
      const glm::quat q = codec::canonical(bone_quat(b[static_cast<std::size_t>(k)]));
      a(i, k, 0) = q.x;
      a(i, k, 1) = q.y;
      a(i, k, 2) = q.z;
      a(i, k, 3) = q.w;
    }
  }
  return out;
}

py::array_t<bool> valid_mask(const codec::Clip& clip) {
  const auto n = static_cast<py::ssize_t>(clip.frames.size());
  py::array_t<bool> out({n, static_cast<py::ssize_t>(codec::kGroupCount)});
  auto a = out.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i)
    for (std::size_t g = 0; g < codec::kGroupCount; ++g)
      a(i, static_cast<py::ssize_t>(g)) =
          clip.frames[static_cast<std::size_t>(i)].group_valid(static_cast<codec::Group>(g));
  return out;
}

// 4x4 homogeneous transforms (columns X', Y', Z', position) of a bone set.
py::array_t<float> transforms(const codec::BoneSet& set) {
  const auto n = static_cast<py::ssize_t>(set.bone_count());
  py::array_t<float> out({n, py::ssize_t{4}, py::ssize_t{4}});
  auto a = out.mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < n; ++k) {
    const codec::Bone& b = set.bone(static_cast<std::size_t>(k));
    const glm::vec3 cols[4] = {b.x_axis, b.y_axis, b.z_axis, b.position};
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 3; ++r) a(k, r, c) = cols[c][r];
      a(k, 3, c) = c == 3 ? 1.0f : 0.0f;
    }
  }
  return out;
}

// signts.Clip.from_arrays: a clip of the standard skeleton from numpy arrays (a
// model's output, another tool's motion), as the importers make one from a file.
using FloatArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string at(const char* name, py::ssize_t frame, py::ssize_t bone) {
  return std::string(name) + "[" + std::to_string(frame) + ", " + std::to_string(bone) + "]";
}

void check_shape(const FloatArray& a, const char* name, py::ssize_t frames, py::ssize_t last) {
  std::string want = "(" + (frames < 0 ? std::string("frames") : std::to_string(frames)) + ", " +
                     std::to_string(codec::kBoneCount) + ", " + std::to_string(last) + ")";
  std::string got = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) got += (d ? ", " : "") + std::to_string(a.shape(d));
  got += a.ndim() == 1 ? ",)" : ")";
  if (a.ndim() != 3 || a.shape(1) != static_cast<py::ssize_t>(codec::kBoneCount) || a.shape(2) != last ||
      (frames >= 0 && a.shape(0) != frames))
    bad_argument(std::string(name) + " must have the shape " + want + ", not " + got);
}

codec::FrameRate rate_argument(const py::object& fps) {
  if (py::isinstance<py::bool_>(fps))
    bad_argument("fps must be a number or (numerator, denominator), not a bool");
  if (py::isinstance<py::tuple>(fps) || py::isinstance<py::list>(fps)) {
    std::vector<long long> t;
    try {
      t = fps.cast<std::vector<long long>>();
    } catch (const py::cast_error&) {
      bad_argument("fps as (numerator, denominator) must be two integers, not " +
                   py::repr(fps).cast<std::string>());
    }
    if (t.size() != 2 || t[0] <= 0 || t[1] <= 0 || t[0] > 0xFFFFFFFFLL || t[1] > 0xFFFFFFFFLL ||
        static_cast<double>(t[0]) / static_cast<double>(t[1]) < 0.01 ||
        static_cast<double>(t[0]) / static_cast<double>(t[1]) > 1000)
      bad_argument(
          "fps as (numerator, denominator) must be two positive integers, 0.01 to 1000 frames a second");
    return {static_cast<std::uint32_t>(t[0]), static_cast<std::uint32_t>(t[1])};
  }
  double f = 0;
  try {
    f = fps.cast<double>();
  } catch (const py::cast_error&) {
    bad_argument("fps must be a number or (numerator, denominator), not " +
                 py::repr(fps).cast<std::string>());
  }
  if (!(f >= 0.01 && f <= 1000))
    bad_argument("fps must be 0.01 to 1000 frames a second, not " + py::repr(fps).cast<std::string>());
  return signts::import::rate_from_fps(f);
}

codec::Clip clip_from_arrays(
    const FloatArray& quats, const std::optional<FloatArray>& positions,
    const std::optional<py::array_t<bool, py::array::c_style | py::array::forcecast>>& valid,
    const py::object& fps, const std::string& space,
    const std::vector<std::pair<std::string, std::string>>& meta) {
  const bool global = is_global(space);
  check_shape(quats, "quaternions", -1, 4);
  const py::ssize_t n = quats.shape(0);
  if (n == 0) bad_argument("quaternions has no frames: a clip needs at least one");
  if (positions) check_shape(*positions, "positions", n, 3);
  if (valid && (valid->ndim() != 2 || valid->shape(0) != n ||
                valid->shape(1) != static_cast<py::ssize_t>(codec::kGroupCount)))
    bad_argument("valid must have the shape (" + std::to_string(n) + ", 4): a flag for each frame and group");
  const codec::Skeleton& skel = codec::Skeleton::standard();
  codec::Clip clip;
  clip.rate = rate_argument(fps);
  clip.meta = meta;
  if (clip.meta_value("source").empty()) clip.set_meta("source", "numpy arrays (signts.Clip.from_arrays)");
  const auto q = quats.unchecked<3>();
  std::optional<decltype(positions->unchecked<3>())> pos;
  if (positions) pos.emplace(positions->unchecked<3>());
  clip.frames.reserve(static_cast<std::size_t>(n));
  std::vector<glm::mat3> rot(codec::kBoneCount);
  for (py::ssize_t i = 0; i < n; ++i) {
    for (py::ssize_t k = 0; k < static_cast<py::ssize_t>(codec::kBoneCount); ++k) {
      // Scaled by the largest component first: (1e200, 0, 0, 0) is a rotation too.
      const double big = std::max(
          {std::fabs(q(i, k, 0)), std::fabs(q(i, k, 1)), std::fabs(q(i, k, 2)), std::fabs(q(i, k, 3))});
      const double sc = big > 0 && std::isfinite(big) ? big : 1.0;
      const double x = q(i, k, 0) / sc, y = q(i, k, 1) / sc, z = q(i, k, 2) / sc, w = q(i, k, 3) / sc;
      const double norm = std::sqrt(x * x + y * y + z * z + w * w);
      if (!std::isfinite(norm) || norm < 1e-6)
        bad_argument(at("quaternions", i, k) + " is " + (std::isfinite(norm) ? "zero" : "not finite") +
                     ": a rotation needs a quaternion (x, y, z, w) of non-zero length");
      rot[static_cast<std::size_t>(k)] =
          glm::mat3_cast(glm::quat(static_cast<float>(w / norm), static_cast<float>(x / norm),
                                   static_cast<float>(y / norm), static_cast<float>(z / norm)));
    }
    std::vector<codec::Bone> bones(codec::kBoneCount);
    for (std::size_t k = 0; k < codec::kBoneCount; ++k) {
      codec::Bone& b = bones[k];
      b = skel.rest[k];
      glm::mat3 r = rot[k];
      // Without positions, a global rotation is made local here and the joint stays
      // where the skeleton has it in the parent's frame.
      if (global && !positions && skel.bones[k].parent != codec::kNoParent)
        r = glm::transpose(rot[static_cast<std::size_t>(skel.bones[k].parent)]) * r;
      b.x_axis = r[0];
      b.y_axis = r[1];
      b.z_axis = r[2];
      if (positions) {
        for (int c = 0; c < 3; ++c) {
          const double v = (*pos)(i, static_cast<py::ssize_t>(k), c);
          if (!std::isfinite(v) || std::fabs(v) > 1e7)
            bad_argument(at("positions", i, static_cast<py::ssize_t>(k)) +
                         " is not a finite position within 10 km (mm)");
          b.position[c] = static_cast<float>(v);
        }
      }
    }
    codec::Frame f;
    if (global && positions) {
      codec::BoneSet set(skel);
      set.to_global();
      for (std::size_t k = 0; k < codec::kBoneCount; ++k) set.set_bone(k, bones[k]);
      set.to_local();
      f.bones.assign(set.bones().begin(), set.bones().end());
    } else {
      f.bones = std::move(bones);
    }
    f.valid = 0;
    for (std::size_t g = 0; g < codec::kGroupCount; ++g)
      if (!valid || valid->at(i, static_cast<py::ssize_t>(g))) f.valid |= static_cast<std::uint8_t>(1u << g);
    clip.frames.push_back(std::move(f));
  }
  return clip;
}

py::dict stats_dict(const codec::ErrorStats& s) {
  py::dict d;
  d["max"] = s.max;
  d["p99"] = s.p99;
  d["rms"] = s.rms;
  d["samples"] = s.samples;
  return d;
}
py::dict group_dict(const codec::GroupErrors& g) {
  py::dict d;
  d["orient_deg"] = stats_dict(g.orient_deg);
  d["end_mm"] = stats_dict(g.end_mm);
  d["tip_mm"] = stats_dict(g.tip_mm);
  d["shell_mm"] = stats_dict(g.shell_mm);
  d["face_mm"] = stats_dict(g.face_mm);
  return d;
}
py::dict error_dict(const codec::ErrorReport& e) {
  py::dict d;
  d["frames_compared"] = e.frames_compared;
  d["overall"] = group_dict(e.overall);
  py::dict groups;
  for (std::size_t g = 0; g < codec::kGroupCount; ++g) groups[group_label(g)] = group_dict(e.groups[g]);
  d["groups"] = groups;
  return d;
}

// The v4 options of `signts encode` (--max-error-mm, --kbps, --key-interval,
// --v4-revision): None leaves the codec's default.
struct V4Options {
  std::optional<float> max_error_mm, kbps;
  std::optional<int> key_interval, revision;
};

codec::EncoderConfig encoder_config(const std::string& name, std::optional<float> stddev_threshold,
                                    std::optional<float> zero_interval, std::optional<float> one_interval,
                                    const std::optional<std::string>& tables, const V4Options& v4 = {}) {
  codec::EncoderConfig c;
  c.codec = codec_id(name);
  if (stddev_threshold) c.stddev_threshold = *stddev_threshold;
  if (zero_interval) c.zero_interval = *zero_interval;
  if (one_interval) c.one_interval = *one_interval;
  if ((v4.max_error_mm || v4.kbps || v4.key_interval || v4.revision) && c.codec != codec::CodecId::V4)
    bad_argument("max_error_mm, kbps, key_interval and v4_revision are v4 options (codec='v4')");
  if (v4.max_error_mm) c.max_error_mm = *v4.max_error_mm;
  if (v4.kbps) c.target_kbps = *v4.kbps;
  if (v4.key_interval) {
    if (*v4.key_interval < 1 || *v4.key_interval > 255)  // 0 is the config's "default": not a value to give
      bad_argument("key_interval must be 1..255 frames");
    c.key_interval = *v4.key_interval;
  }
  if (v4.max_error_mm && v4.kbps)
    bad_argument("give max_error_mm (the tolerance) or kbps (a rate: the tolerance is searched), not both");
  if (v4.revision) c.v4_revision = *v4.revision;
  if (tables) {
    c.tables = take(codec::read_tables_file(*tables), *tables);
    c.tables_trained = true;
  }
  check(c.validate());
  return c;
}

// What `signts encode` warns of: a large v4 header, what the stream leaves
// out of the clip, a --kbps target missed.
void say_encode_warnings(const codec::Clip& clip, const codec::EncoderConfig& config,
                         const codec::EncodedStream& stream) {
  std::vector<std::string> w{codec::header_size_warning(stream.header)};
  for (std::string& x : codec::clip_warnings(clip, stream.header)) w.push_back(std::move(x));
  if (config.codec == codec::CodecId::V4 && config.target_kbps > 0 && !clip.frames.empty()) {
    const std::size_t total =
        codec::stream_payload_bytes(stream, codec::header_interval_frames(stream.header));
    w.push_back(codec::rate_target_missed(config, stream.header,
                                          static_cast<double>(total) * 8 / clip.duration_s() / 1000));
  }
  warn_all(w);
}

py::bytes encode(const codec::Clip& clip, const std::string& name, std::optional<float> stddev_threshold,
                 std::optional<float> zero_interval, std::optional<float> one_interval,
                 const std::optional<std::string>& tables, std::optional<float> max_error_mm,
                 std::optional<float> kbps, std::optional<int> key_interval, std::optional<int> v4_revision) {
  const auto config = encoder_config(name, stddev_threshold, zero_interval, one_interval, tables,
                                     {max_error_mm, kbps, key_interval, v4_revision});
  const auto stream = take(codec::encode_clip(clip, config));
  say_encode_warnings(clip, config, stream);
  // As `signts encode`: v4 repeats its header before every key frame, the others once a second.
  const auto bytes = codec::serialize_stream(stream, codec::header_interval_frames(stream.header));
  return py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

codec::Clip decode(const py::bytes& data) {
  const std::string s = data;
  const auto* p = reinterpret_cast<const std::uint8_t*>(s.data());
  return codec::clip_from_stream(take(codec::decode_stream(core::ByteSpan(p, s.size()))));
}

py::dict evaluate(const codec::Clip& clip, const std::string& name, std::optional<float> stddev_threshold,
                  std::optional<float> zero_interval, std::optional<float> one_interval,
                  const std::optional<std::string>& tables, std::optional<float> max_error_mm,
                  std::optional<float> kbps, std::optional<int> key_interval,
                  std::optional<int> v4_revision) {
  const auto config = encoder_config(name, stddev_threshold, zero_interval, one_interval, tables,
                                     {max_error_mm, kbps, key_interval, v4_revision});
  const auto stream = take(codec::encode_clip(clip, config));
  say_encode_warnings(clip, config, stream);
  auto decoder = take(codec::create_decoder(stream.header));
  codec::Clip decoded = clip;
  decoded.frames.clear();
  for (const auto& au : stream.units) check(decoder->decode(au, decoded.frames));
  std::vector<std::size_t> sizes;
  for (const auto& au : stream.units) sizes.push_back(au.size());
  const auto rate = codec::es_rate(sizes, stream.first_frame, clip.rate, clip.frames.size());
  py::dict d = error_dict(codec::compare_clips(clip, decoded));
  d["codec"] = codec::codec_name(stream.header.codec);
  d["frames"] = clip.frames.size();
  d["fps"] = clip.rate.fps();
  d["access_units"] = stream.units.size();
  d["es_bytes"] = rate.bytes;
  d["es_kbps_mean"] = rate.kbps_mean;
  d["es_kbps_peak"] = rate.kbps_peak;
  d["header_bytes"] = codec::write_stream_header(stream.header).size();
  // As `signts eval --json`: the stream with its headers repeated at the codec's cadence.
  const std::size_t interval = codec::header_interval_frames(stream.header);
  const std::size_t total = codec::stream_payload_bytes(stream, interval);
  d["header_interval_frames"] = interval;
  d["es_total_bytes"] = total;
  d["es_kbps_total_mean"] =
      clip.frames.empty() ? 0.0 : static_cast<double>(total) * 8 / clip.duration_s() / 1000;
  if (auto p = codec::v4_parameters(stream.header)) {
    py::dict v4;
    v4["max_error_mm"] = p->max_error_mm();
    v4["target_kbps"] =
        p->target_kbps_x10 ? py::object(py::float_(p->target_kbps())) : py::object(py::none());
    v4["mode"] = p->target_kbps_x10 ? "rate" : "error";
    v4["key_interval"] = p->key_interval;
    v4["revision"] = p->revision;
    d["v4"] = v4;
  }
  return d;
}

struct FileSink final : ts::PacketSink {
  core::AtomicFile& file;
  explicit FileSink(core::AtomicFile& f) : file(f) {}
  core::Result<void> write(std::span<const std::uint8_t> r) override {
    return file.write(r.data(), r.size());
  }
};

std::vector<std::uint8_t> as_unit(codec::UnitType type, core::ByteSpan payload) {
  std::vector<std::uint8_t> out;
  codec::append_unit(out, type, payload);
  return out;
}

py::dict mux(const std::filesystem::path& input_path, const codec::Clip& clip,
             const std::filesystem::path& output_path, const std::string& name,
             std::optional<std::uint16_t> pid, std::optional<std::uint16_t> program, const std::string& mode,
             bool replace_motion, std::optional<float> max_error_mm, std::optional<float> kbps,
             std::optional<int> key_interval, double pack_ms, const std::string& pack_mode, bool strict) {
  const std::string input = input_path.string(), output = output_path.string();
  check(core::check_output_is_not_input(output, input));
  const codec::EncoderConfig config = encoder_config(name, std::nullopt, std::nullopt, std::nullopt,
                                                     std::nullopt, {max_error_mm, kbps, key_interval});
  if (!(pack_ms >= 0 && pack_ms <= 1000)) bad_argument("pack_ms must be a delay of 0..1000 ms");
  const auto pm = ts::parse_pack_mode(pack_mode);
  if (!pm) bad_argument("pack_mode must be 'split' or 'whole', not '" + pack_mode + "'");
  const auto stream = take(codec::encode_clip(clip, config));
  // The carriage rules `signts mux` follows (docs/format/ts-carriage.md): the
  // header at the codec's cadence, each unit at its frame's PTS, v4 packed.
  const auto header = as_unit(codec::UnitType::StreamHeader, codec::write_stream_header(stream.header));
  std::vector<std::vector<std::uint8_t>> framed;
  framed.reserve(stream.units.size());
  for (const auto& au : stream.units) framed.push_back(as_unit(codec::UnitType::AccessUnit, au));
  const bool v4 = stream.header.codec == codec::CodecId::V4;
  const ts::CarriageRules rules{stream.header.rate.num, stream.header.rate.den,
                                codec::header_interval_frames(stream.header), v4 ? pack_ms : 0.0, *pm};
  const std::vector<ts::MotionUnit> units =
      ts::carry_units(header, std::move(framed), stream.first_frame, rules);
  ts::MuxConfig mc;
  mc.pid = pid;
  mc.program = program;
  mc.replace_motion = replace_motion;
  mc.truncate_at_end = !strict;  // as signts mux without --strict
  mc.skip_late_start = !strict;
  // As signts mux: the PMT announces the motion's peak rate, and 'auto' weighs
  // the input's null packets against it (decision 0020 addendum).
  mc.max_bitrate_bps = take(ts::announced_bitrate(units));
  if (mode == "insert")
    mc.mode = ts::MuxMode::Insert;
  else if (mode == "auto")
    mc.mode = ts::MuxMode::Auto;  // as signts mux (decision 0020)
  else if (mode != "replace")
    bad_argument("mode must be 'auto', 'replace' or 'insert', not '" + mode + "'");
  auto source = take(ts::FileSource::open(input), input);
  auto reader = take(ts::PacketReader::open(*source), input);
  auto file = take(core::AtomicFile::create(output), output);
  FileSink sink(file);
  const auto stats = take(ts::mux_motion(reader, ts::units_from(units), sink, mc), input);
  check(file.commit(), output);
  py::dict d;
  d["program"] = stats.program;
  d["pid"] = stats.pid;
  d["pmt_pid"] = stats.pmt_pid;
  d["pcr_pid"] = stats.pcr_pid;
  d["packets_in"] = stats.packets_in;
  d["packets_out"] = stats.packets_out;
  d["motion_packets"] = stats.motion_packets;
  d["nulls_replaced"] = stats.nulls_replaced;
  d["replaced_pids"] = stats.replaced_pids;
  d["mode"] = stats.mode == "insert" ? "insert" : "replace";
  d["pack_mode"] = v4 && pack_ms > 0 && units.size() < stream.units.size() ? py::object(py::str(pack_mode))
                                                                           : py::object(py::none());
  d["max_bitrate_kbps"] = static_cast<double>(mc.max_bitrate_bps) / 1000;
  d["warnings"] = stats.warnings;
  d["pes_count"] = stats.pes_count;
  d["min_margin_s"] = stats.min_margin_s;
  d["max_lead_s"] = stats.max_lead_s;
  return d;
}

codec::Clip demux(const std::filesystem::path& input_path, std::optional<std::uint16_t> pid,
                  std::optional<std::uint16_t> program) {
  const std::string input = input_path.string();
  auto source = take(ts::FileSource::open(input), input);
  auto reader = take(ts::PacketReader::open(*source), input);
  codec::StreamDecoder decoder;
  std::vector<codec::Frame> frames;
  ts::DemuxConfig dc;
  dc.pid = pid;
  dc.program = program;
  const auto stats = take(ts::demux_motion(reader, dc,
                                           [&](ts::DemuxedUnit&& u) -> core::Result<void> {
                                             if (!u.has_pts)
                                               decoder.push_continued(u.payload, frames);
                                             else
                                               decoder.push(u.payload, u.pts.ticks, frames);
                                             return {};
                                           }),
                          input);
  if (!decoder.header())
    raise(core::Error(core::ErrorCode::NotFound,
                      "no signts stream header on PID " + std::to_string(stats.pid.value_or(0))),
          input);
  codec::DecodedStream d;
  d.header = *decoder.header();
  d.frames = std::move(frames);
  codec::Clip clip = codec::clip_from_stream(d);
  clip.set_meta("source", input);
  return clip;
}

py::dict window_dict(const ts::WindowRef& w) {
  py::dict d;
  d["start_s"] = w.start_s;
  d["end_s"] = w.end_s;
  d["first_packet"] = w.first_packet;
  d["bps"] = w.bps;
  return d;
}

py::dict bitrate(const std::filesystem::path& input_path, double window_s,
                 const std::vector<std::string>& budgets) {
  const std::string input = input_path.string();
  ts::BitrateConfig config;
  config.window_s = window_s;
  for (const auto& b : budgets) config.budgets.push_back(take(ts::parse_budget(b)));
  check(config.validate());
  auto source = take(ts::FileSource::open(input), input);
  auto reader = take(ts::PacketReader::open(*source), input);
  const auto r = take(ts::analyze_bitrate(reader, config), input);
  py::dict d;
  d["time_base"] = std::string(ts::to_string(r.time_base));
  d["pcr_pid"] = r.pcr_pid;
  d["program"] = r.program;
  d["packets"] = r.packets;
  d["duration_s"] = r.duration_s;
  d["ts_bps"] = r.ts_bps;
  d["null_bps"] = r.null_bps;
  d["null_share"] = r.null_share;
  d["pcr_count"] = r.pcr_count;
  d["window_s"] = r.window_s;
  d["windows"] = r.windows;
  py::list pids;
  for (const auto& p : r.pids) {
    py::dict e;
    e["pid"] = p.pid;
    e["kind"] = std::string(ts::to_string(p.kind));
    e["program"] = p.program;
    e["packets"] = p.packets;
    e["share"] = p.share;
    e["avg_bps"] = p.avg_bps;
    e["min_bps"] = p.min_bps;
    e["max_bps"] = p.max_bps;
    e["max_window"] = window_dict(p.max_window);
    e["cc_errors"] = p.cc_errors;
    e["windows_over_budget"] = p.windows_over_budget;
    pids.append(e);
  }
  d["pids"] = pids;
  py::list violations;
  for (const auto& v : ts::check(r, ts::Limits{config.budgets, false})) {
    py::dict e;
    e["pid"] = v.pid;
    e["budget_bps"] = v.budget_bps;
    e["measured_bps"] = v.measured_bps;
    e["average"] = v.average;
    e["where"] = window_dict(v.where);
    e["windows_over"] = v.windows_over;
    violations.append(e);
  }
  d["violations"] = violations;
  return d;
}

// A TS opened for reading packet by packet: the Python file-like object over
// FileSource + PacketReader (M2TS and other record sizes are detected).
class TsReader {
 public:
  explicit TsReader(std::string path) : path_(std::move(path)) {
    source_ = take(ts::FileSource::open(path_), path_);
    reader_.emplace(take(ts::PacketReader::open(*source_), path_));
  }
  const std::string& path() const { return path_; }
  bool closed() const { return !reader_; }
  std::uint64_t packets_read() const { return packets_; }
  std::optional<std::uint64_t> last_offset() const { return last_offset_; }
  // The next 188-byte packet, or None at the end of the file.
  std::optional<py::bytes> read() {
    if (!reader_) throw py::value_error("I/O operation on a closed TsReader (" + path_ + ")");
    const ts::RawPacket* p = take(reader_->next(), path_);
    if (p == nullptr) return std::nullopt;
    ++packets_;
    last_offset_ = p->byte_offset;
    return py::bytes(reinterpret_cast<const char*>(p->data), ts::kPacketSize);
  }
  py::bytes next() {
    auto p = read();
    if (!p) throw py::stop_iteration();
    return *p;
  }
  void close() {
    reader_.reset();
    source_.reset();
  }
  std::string repr() const {
    return "<signts.TsReader '" + path_ + "' " + (closed() ? "closed" : "open") + ", " +
           std::to_string(packets_) + " packets read>";
  }

 private:
  std::string path_;
  std::unique_ptr<ts::FileSource> source_;
  std::optional<ts::PacketReader> reader_;
  std::uint64_t packets_ = 0;
  std::optional<std::uint64_t> last_offset_;
};

// A TS written atomically (core::AtomicFile): nothing appears under the final
// name until close()/commit(); leaving a `with` block by an exception discards it.
class TsWriter {
 public:
  explicit TsWriter(std::string path) : path_(std::move(path)) {
    file_.emplace(take(core::AtomicFile::create(path_), path_));
  }
  const std::string& path() const { return path_; }
  bool closed() const { return !file_; }
  bool committed() const { return committed_; }
  std::uint64_t packets_written() const { return packets_; }
  // Whole packets only: a multiple of 188 bytes, each starting with 0x47.
  std::uint64_t write(const py::bytes& data) {
    if (!file_) throw py::value_error("I/O operation on a closed TsWriter (" + path_ + ")");
    const std::string s = data;
    if (s.size() % ts::kPacketSize != 0)
      throw py::value_error("TsWriter.write takes whole 188-byte packets, not " + std::to_string(s.size()) +
                            " bytes");
    for (std::size_t i = 0; i < s.size(); i += ts::kPacketSize)
      if (static_cast<std::uint8_t>(s[i]) != 0x47)
        throw py::value_error("packet " + std::to_string(packets_ + i / ts::kPacketSize) +
                              " does not start with the sync byte 0x47");
    check(file_->write(s), path_);
    packets_ += s.size() / ts::kPacketSize;
    return s.size() / ts::kPacketSize;
  }
  void commit() {
    if (!file_) {
      if (committed_) return;
      throw py::value_error("TsWriter (" + path_ + ") was discarded");
    }
    auto r = file_->commit();
    file_.reset();
    check(r, path_);
    committed_ = true;
  }
  void discard() { file_.reset(); }
  std::string repr() const {
    return "<signts.TsWriter '" + path_ + "' " +
           (committed_ ? "committed"
            : closed() ? "discarded"
                       : "open") +
           ", " + std::to_string(packets_) + " packets written>";
  }

 private:
  std::string path_;
  std::optional<core::AtomicFile> file_;
  bool committed_ = false;
  std::uint64_t packets_ = 0;
};

std::string clip_repr(const codec::Clip& c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "<signts.Clip %zu frames at %u/%u fps (%.2f s), %zu bones>", c.frames.size(),
                c.rate.num, c.rate.den, c.duration_s(), c.skeleton.size());
  return buf;
}

std::vector<std::string> bone_names(const codec::Skeleton& s) {
  std::vector<std::string> names;
  for (const auto& b : s.bones) names.push_back(b.name);
  return names;
}
std::vector<int> parents(const codec::Skeleton& s) {
  std::vector<int> p;
  for (const auto& b : s.bones) p.push_back(b.parent);
  return p;
}

}  // namespace

PYBIND11_MODULE(signts, m) {
  m.doc() =
      "signts: sign-language avatar motion in MPEG-2 transport streams.\n\n"
      "Read and write BAF, import BVH/.pose/OpenPose/MMPose, get clips as numpy arrays,\n"
      "encode and decode with every codec, mux motion into a TS and demux it, and\n"
      "analyse a TS's bitrate. Errors raise signts.Error with the CLI's located message.";
  m.attr("__version__") = codec::version_string();
  // The exception classes in Python, so that str() is the located message (an
  // OSError's own would print "[Errno 2] ...: 'file'" from its attributes).
  py::exec(R"(
class Error(RuntimeError):
    """Raised by every signts function on bad input or a failed output, with the located message
    the command line prints (file, byte offset, packet index or line). Attributes: filename, code
    (e.g. 'truncated', 'io'), line, column, byte_offset, packet_index (None when not known).
    Subclasses: FileError (an OSError) and DataError (a ValueError)."""
    def __str__(self):
        return str(self.args[0]) if self.args else ""

class FileError(Error, OSError):
    """A file cannot be opened, read or written: an OSError with errno, strerror and filename."""

class MissingFileError(FileError, FileNotFoundError):
    """A file that does not exist: a FileNotFoundError."""

class DataError(Error, ValueError):
    """The input is malformed, damaged, of no format signts reads or of an unsupported version, or
    an argument's value is out of range: a ValueError. `code` names the kind, the attributes the
    place."""

class Warning(UserWarning):
    """What the command line prints as a warning (a frame rate assumed, bones left at rest, what a
    codec leaves out): a UserWarning, given with warnings.warn()."""
)",
           m.attr("__dict__"));
  for (const char* name : {"Error", "FileError", "MissingFileError", "DataError", "Warning"})
    m.attr(name).attr("__module__") = "signts";
  g_error = m.attr("Error").ptr();
  g_file_error = m.attr("FileError").ptr();
  g_missing_file_error = m.attr("MissingFileError").ptr();
  g_data_error = m.attr("DataError").ptr();
  g_warning = m.attr("Warning").ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SigntsError& e) {
      set_error(e);
    }
  });

  m.attr("BONE_COUNT") = codec::kBoneCount;
  m.attr("GROUPS") = py::make_tuple("body", "face", "left_hand", "right_hand");
  m.def("codecs", &codec_names, "Names of the codecs this build knows, e.g. ['v1', 'v2', 'v3', 'v4'].");
  m.def(
      "bone_names", [] { return bone_names(codec::Skeleton::standard()); },
      "Names of the 78 bones of the standard skeleton, in bitstream order.");
  m.def(
      "hierarchy", [] { return parents(codec::Skeleton::standard()); },
      "Parent index of every bone of the standard skeleton (-1 for the root).");
  m.def(
      "fingertips",
      [] {
        const auto t = codec::fingertip_bones();
        return std::vector<std::size_t>(t.begin(), t.end());
      },
      "Indices of the ten fingertip bones: left thumb..little, then right thumb..little.");

  py::class_<codec::BoneSet>(m, "BoneSet",
                             "Bone values of one pose with their hierarchy, in local (parent) or global "
                             "(object) space.")
      .def(py::init([] { return codec::BoneSet(); }), "The rest pose of the standard skeleton.")
      .def_property_readonly("bone_count", &codec::BoneSet::bone_count, "Number of bones (78).")
      .def_property_readonly(
          "space",
          [](const codec::BoneSet& b) { return b.space() == codec::Space::Global ? "global" : "local"; },
          "'local' (each bone in its parent's frame) or 'global' (object space).")
      .def_property_readonly("hierarchy", &codec::BoneSet::hierarchy,
                             "Parent index of every bone (-1: root).")
      .def(
          "parent",
          [](const codec::BoneSet& b, long long index) {
            if (index < 0 || index >= static_cast<long long>(b.bone_count()))
              throw py::index_error("bone index " + std::to_string(index) + " out of range 0.." +
                                    std::to_string(b.bone_count() - 1));
            return b.parent(static_cast<std::size_t>(index));
          },
          py::arg("index"), "Parent index of bone `index` (-1: root).")
      .def("to_global", &codec::BoneSet::to_global, "Converts every bone to object space.")
      .def("to_local", &codec::BoneSet::to_local, "Converts every bone to its parent's frame.")
      .def("transforms", &transforms,
           "bone_count x 4 x 4 float32 transforms: columns X', Y', Z' axes and the joint position.")
      .def("__len__", &codec::BoneSet::bone_count, "Number of bones.")
      .def("__repr__", [](const codec::BoneSet& b) {
        return "<signts.BoneSet " + std::to_string(b.bone_count()) + " bones, " +
               (b.space() == codec::Space::Global ? "global" : "local") + ">";
      });

  py::class_<codec::Clip>(m, "Clip",
                          "A motion clip: skeleton, frame rate, notes and frames (local bone values).")
      .def_property_readonly(
          "frame_count", [](const codec::Clip& c) { return c.frames.size(); }, "Number of frames.")
      .def_property_readonly(
          "fps", [](const codec::Clip& c) { return c.rate.fps(); }, "Frames per second (a float).")
      .def_property_readonly(
          "rate", [](const codec::Clip& c) { return py::make_tuple(c.rate.num, c.rate.den); },
          "(numerator, denominator) of the frame rate.")
      .def_property_readonly("duration_s", &codec::Clip::duration_s, "frame_count / fps, in seconds.")
      .def_property_readonly(
          "meta", [](const codec::Clip& c) { return c.meta; },
          "Ordered (key, value) notes, as in the BAF header.")
      .def_property_readonly(
          "bone_names", [](const codec::Clip& c) { return bone_names(c.skeleton); },
          "Names of the clip's bones, in bitstream order.")
      .def_property_readonly(
          "hierarchy", [](const codec::Clip& c) { return parents(c.skeleton); },
          "Parent index of every bone (-1: root).")
      .def("positions", &positions, py::arg("space") = "global",
           "frames x bones x 3 float32 joint positions ('global': object space, or 'local').")
      .def("quaternions", &quaternions, py::arg("space") = "global",
           "frames x bones x 4 float32 unit quaternions (x, y, z, w), w >= 0.")
      .def("valid", &valid_mask, "frames x 4 bool: whether each group (signts.GROUPS) was captured.")
      .def(
          "pts_90k",
          [](const codec::Clip& c) {
            std::vector<std::optional<std::int64_t>> p;
            for (const auto& f : c.frames) p.push_back(f.pts_90k);
            return p;
          },
          "Presentation time of every frame (90 kHz) when it came from a TS, else None.")
      .def(
          "bone_set",
          [](const codec::Clip& c, std::int64_t i) {
            const auto n = static_cast<std::int64_t>(c.frames.size());
            if (i < -n || i >= n)
              throw py::index_error("frame " + std::to_string(i) + " of " + std::to_string(n));
            return codec::BoneSet(c.skeleton, c.frames[static_cast<std::size_t>(i < 0 ? i + n : i)].bones);
          },
          py::arg("frame"),
          "The bones of one frame (local space) as a BoneSet; -1 is the last, as in a list.")
      .def(
          "__len__", [](const codec::Clip& c) { return c.frames.size(); }, "Number of frames.")
      .def_static(
          "from_arrays", &clip_from_arrays, py::arg("quaternions"), py::arg("positions") = py::none(),
          py::kw_only(), py::arg("valid") = py::none(), py::arg("fps") = 25.0, py::arg("space") = "global",
          py::arg("meta") = std::vector<std::pair<std::string, std::string>>{},
          "A clip of the standard skeleton from arrays, as quaternions() and positions() give "
          "them: quaternions frames x 78 x 4 (x, y, z, w; normalised here), positions frames x 78 x 3 "
          "in mm (None: the skeleton's joints), valid frames x 4 bool (None: every group captured), "
          "fps a number or (numerator, denominator), space 'global' (object space, the default, as "
          "quaternions() and positions() give them by default) or 'local' (each bone in its parent's "
          "frame), meta a list of (key, value) notes. Bone lengths are the "
          "skeleton's. Raises signts.DataError naming the array and [frame, bone] of a bad value.")
      .def("__repr__", &clip_repr);

  m.def(
      "generate",
      [](double seconds, std::uint32_t seed) {
        // As `signts generate --seconds` (a negative or NaN length crashed, 1e12 ran on).
        if (!(seconds > 0 && seconds <= 86400))
          bad_argument("seconds must be a number in (0, 86400], not " + std::to_string(seconds));
        codec::GeneratorOptions o;
        o.seconds = seconds;
        o.seed = seed;
        return codec::generate_motion(o);
      },
      py::arg("seconds") = 10.0, py::arg("seed") = 1, "Synthetic signing-like motion at 25 fps.");
  m.def(
      "read_baf",
      [](const std::filesystem::path& path) { return take(codec::read_baf(path.string()), path.string()); },
      py::arg("path"), "Reads a BAF file.");
  m.def(
      "write_baf",
      [](const std::filesystem::path& path, const codec::Clip& clip) {
        check(codec::write_baf(path.string(), clip), path.string());
      },
      py::arg("path"), py::arg("clip"), "Writes a clip as BAF (atomically).");
  m.def(
      "import_motion",
      [](const std::filesystem::path& file, double fps, const py::object& rotate, double aspect,
         double source_fps, const std::string& smooth, const std::optional<std::filesystem::path>& map,
         bool fixed_root) {
        const std::string path = file.string();
        signts::import::ImportOptions o;
        if (!(fps >= 0 && fps <= 1000)) bad_argument("fps: a rate of 0 (keep the source's) to 1000 frames/s");
        if (!(source_fps >= 0 && source_fps <= 1000))
          bad_argument("source_fps: a rate of 0 (the file's, else 25) to 1000 frames/s");
        o.fps = fps;
        o.source_fps = source_fps;
        if (!(aspect >= 0)) bad_argument("aspect: the picture's width / height, or 0 to estimate it");
        o.aspect = aspect;
        o.smoothing = take(signts::import::parse_smoothing(smooth));
        if (map) o.map_file = map->string();
        o.fixed_root = fixed_root;
        if (!rotate.is_none()) {
          if (py::isinstance<py::str>(rotate) && rotate.cast<std::string>() == "auto")
            o.rotate_cw = -1;
          else if (py::isinstance<py::int_>(rotate))
            o.rotate_cw = rotate.cast<int>();
          else
            bad_argument("rotate: 'auto', 0, 90, 180 or 270");
        }
        signts::import::ImportDetails details;
        auto clip = take(signts::import::import_file(path, o, &details));
        warn_all(details.warnings);
        return clip;
      },
      py::arg("path"), py::arg("fps") = 0.0, py::kw_only(), py::arg("rotate") = "auto",
      py::arg("aspect") = 0.0, py::arg("source_fps") = 0.0, py::arg("smooth") = "none",
      py::arg("map") = py::none(), py::arg("fixed_root") = false,
      "Imports BVH, MediaPipe .pose, OpenPose or MMPose JSON (what `signts import` reads); "
      "fps > 0 resamples; rotate: keypoints, the picture turned clockwise first (0, 90, 180, 270; "
      "'auto' turns a signer whose head points sideways or down; the clip's meta 'upright' says); "
      "aspect: keypoints normalised to the picture in a file without its size, the picture's width / "
      "height (0: estimated from the body; the clip's meta 'aspect' says); source_fps: the rate of a "
      "source without one (OpenPose JSON; 0: 25); smooth: 'none', 'one-euro' or 'one-euro:MINCUTOFF,BETA'; "
      "map: a BVH bone map file (docs/format/import.md §3.1); fixed_root: a BVH root without "
      "translation. What `signts import` warns of is given as signts.Warning; path may be a str or an "
      "os.PathLike.");

  m.def(
      "export_bvh",
      [](const codec::Clip& clip, const std::filesystem::path& path) {
        check(signts::import::export_bvh(clip, path.string()), path.string());
      },
      py::arg("clip"), py::arg("path"),
      "Writes the clip as BVH of the 78-bone skeleton (atomically), as `signts export -o clip.bvh`.");
  m.def(
      "export_pose",
      [](const codec::Clip& clip, const std::filesystem::path& path) {
        check(signts::import::export_pose(clip, path.string()), path.string());
      },
      py::arg("clip"), py::arg("path"),
      "Writes the clip as a .pose file (pose-format v0.2, MediaPipe Holistic keypoints; atomically), as "
      "`signts export -o clip.pose`.");

  const char* codec_doc =
      "codec: a name from signts.codecs(); stddev_threshold, zero_interval, one_interval: v2/v3 "
      "options; tables: a tables file from `signts train`.";
  const char* v4_doc =
      " v4 (as `signts encode`): max_error_mm (the object-space tolerance, default 1.0), kbps (a rate "
      "target, headers included, instead: the tolerance is searched), key_interval (frames between key "
      "frames, default one second), v4_revision (3 or 4, default the newest).";
  m.def("encode", &encode, py::arg("clip"), py::arg("codec") = "v1", py::kw_only(),
        py::arg("stddev_threshold") = py::none(), py::arg("zero_interval") = py::none(),
        py::arg("one_interval") = py::none(), py::arg("tables") = py::none(),
        py::arg("max_error_mm") = py::none(), py::arg("kbps") = py::none(),
        py::arg("key_interval") = py::none(), py::arg("v4_revision") = py::none(),
        (std::string("Encodes a clip to .sgn stream bytes. ") + codec_doc + v4_doc).c_str());
  m.def("decode", &decode, py::arg("data"), "Decodes .sgn stream bytes to a clip.");
  m.def(
      "eval", &evaluate, py::arg("clip"), py::arg("codec") = "v1", py::kw_only(),
      py::arg("stddev_threshold") = py::none(), py::arg("zero_interval") = py::none(),
      py::arg("one_interval") = py::none(), py::arg("tables") = py::none(),
      py::arg("max_error_mm") = py::none(), py::arg("kbps") = py::none(),
      py::arg("key_interval") = py::none(), py::arg("v4_revision") = py::none(),
      (std::string("Encodes and decodes a clip; returns rate and error as a dict: the rates of `signts eval "
                   "--json` (es_kbps_mean, es_kbps_peak, es_kbps_total_mean with the headers, header_bytes "
                   "without the unit framing, v4: the parameters used), the errors under 'overall' and "
                   "'groups' (each figure a dict of max, p99, rms, samples). ") +
       codec_doc + v4_doc)
          .c_str());
  m.def("mux", &mux, py::arg("input"), py::arg("clip"), py::arg("output"), py::kw_only(),
        py::arg("codec") = "v1", py::arg("pid") = py::none(), py::arg("program") = py::none(),
        py::arg("mode") = "auto", py::arg("replace_motion") = false, py::arg("max_error_mm") = py::none(),
        py::arg("kbps") = py::none(), py::arg("key_interval") = py::none(),
        py::arg("pack_ms") = ts::kDefaultPackMs, py::arg("pack_mode") = "split", py::arg("strict") = false,
        "Encodes a clip and injects it into the TS `input`, writing `output`; returns the mux statistics. "
        "mode: 'replace' takes null packets, 'insert' adds packets, 'auto' (default, as `signts mux`) "
        "replaces unless the input has no null packet in its first second (then inserts, with a warning "
        "in the result's 'warnings'). replace_motion=True re-signs: the motion stream the programme "
        "carries is taken out (its packets become null packets) and the new one takes its PID "
        "('replaced_pids'). v4 (codec='v4', with max_error_mm, kbps, key_interval as encode()): "
        "consecutive units are packed into PES, as `signts mux` packs them: pack_ms (default 120) of "
        "delay at most, pack_mode 'split' (default) or 'whole' ('pack_mode' in the result). strict=True "
        "refuses, as `signts mux --strict`, a motion longer than the TS or starting before it.");
  m.def("demux", &demux, py::arg("input"), py::kw_only(), py::arg("pid") = py::none(),
        py::arg("program") = py::none(), "Reads and decodes the motion of a TS; returns a clip with PTS.");
  py::class_<TsReader>(m, "TsReader",
                       "A transport stream opened for reading, packet by packet (also M2TS). Use it in a "
                       "`with` block or close() it; iterating yields each 188-byte packet as bytes.")
      .def(py::init([](const std::filesystem::path& p) { return std::make_unique<TsReader>(p.string()); }),
           py::arg("path"), "Opens `path` (a str or os.PathLike); errors raise signts.Error.")
      .def_property_readonly("path", &TsReader::path, "The file name given.")
      .def_property_readonly("closed", &TsReader::closed, "True after close().")
      .def_property_readonly("packets_read", &TsReader::packets_read, "Packets returned so far.")
      .def_property_readonly("last_offset", &TsReader::last_offset,
                             "Byte offset of the last packet's sync byte in the file, or None.")
      .def("read", &TsReader::read, "The next 188-byte packet as bytes, or None at the end of the file.")
      .def("close", &TsReader::close, "Closes the file; further reads raise ValueError. Safe to repeat.")
      .def(
          "__iter__", [](TsReader& r) -> TsReader& { return r; },
          "The reader itself (an iterator of packets).")
      .def("__next__", &TsReader::next, "The next packet; StopIteration at the end.")
      .def(
          "__enter__", [](TsReader& r) -> TsReader& { return r; }, "Returns the reader.")
      .def(
          "__exit__", [](TsReader& r, const py::args&) { r.close(); }, "Closes the reader.")
      .def("__repr__", &TsReader::repr);

  py::class_<TsWriter>(m, "TsWriter",
                       "A transport stream written atomically: packets go to a temporary file that "
                       "close() renames to `path`. A `with` block commits on success and discards the "
                       "file when it ends by an exception.")
      .def(py::init([](const std::filesystem::path& p) { return std::make_unique<TsWriter>(p.string()); }),
           py::arg("path"), "Creates the temporary file beside `path` (a str or os.PathLike).")
      .def_property_readonly("path", &TsWriter::path, "The final file name.")
      .def_property_readonly("closed", &TsWriter::closed, "True after close(), commit() or discard().")
      .def_property_readonly("committed", &TsWriter::committed, "True once the file is under its final name.")
      .def_property_readonly("packets_written", &TsWriter::packets_written, "Packets written so far.")
      .def("write", &TsWriter::write, py::arg("data"),
           "Writes whole packets (a multiple of 188 bytes, each starting with 0x47); returns how many.")
      .def("commit", &TsWriter::commit, "Renames the file to its final name. Safe to repeat.")
      .def("close", &TsWriter::commit, "The same as commit(), as for a Python file.")
      .def("discard", &TsWriter::discard, "Removes the temporary file; nothing is written under `path`.")
      .def(
          "__enter__", [](TsWriter& w) -> TsWriter& { return w; }, "Returns the writer.")
      .def(
          "__exit__",
          [](TsWriter& w, const py::object& type, const py::object&, const py::object&) {
            if (type.is_none())
              w.commit();
            else
              w.discard();
          },
          "Commits, or discards when the block raised.")
      .def("__repr__", &TsWriter::repr);

  m.def("bitrate", &bitrate, py::arg("input"), py::kw_only(), py::arg("window_s") = 1.0,
        py::arg("budgets") = std::vector<std::string>{},
        "Bitrate report of a TS as a dict; budgets like ['motion=64k', '0x100=5M'] are checked.");
}
