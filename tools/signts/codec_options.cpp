// SPDX-License-Identifier: MIT
#include "codec_options.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <glm/geometric.hpp>

#include "signts/codec/baf.hpp"
#include "signts/codec/v2_tables.hpp"
#include "signts/codec/v4_params.hpp"
#include "signts/core/file.hpp"
#include "signts/import/clip_filters.hpp"
#include "signts/import/importer.hpp"

namespace signts::tools {

void add_codec_options(ArgParser& args) {
  args.option("codec", 'c', "NAME", "codec: v1, v2, v3 or v4 (default v1)")
      .option("threshold", 0, "SD",
              "v2/v3: components with a standard deviation below SD are not sent (default 0.02)")
      .option("zero-interval", 0, "X", "v2/v3: |value| < X is coded as 0.0 (default 0.1)")
      .option("one-interval", 0, "X", "v2/v3: value > X is coded as 1.0, < -X as -1.0 (default 0.9)")
      .option("tables", 0, "FILE", "v2/v3: tables from `signts train` (default: computed from the clip)")
      .option("max-error-mm", 0, "MM", "v4: object-space tolerance in mm (default 1.0)")
      .option("kbps", 0, "RATE", "v4: target rate in kbit/s, headers included; the tolerance is searched")
      .option("key-interval", 0, "FRAMES", "v4: frames between key frames (default: 1 s of frames)")
      .option("v4-revision", 0, "N",
              "v4: syntax revision to write: 4 (default, trained initial probabilities) or 3 (for decoders "
              "that predate revision 4)");
}

core::Result<codec::EncoderConfig> codec_config_from(const ArgParser& args) {
  using core::Error;
  using core::ErrorCode;
  codec::EncoderConfig c;
  const std::string name = args.get_or("codec", "v1");
  auto id = codec::parse_codec_id(name);
  if (!id) return Error(ErrorCode::InvalidArgument, "unknown codec '" + name + "' (v1, v2, v3, v4)");
  c.codec = *id;
  auto number = [&](const char* opt, float& slot) -> core::Result<void> {
    if (auto v = args.get(opt)) {
      auto d = parse_double(*v);
      if (!d)
        return Error(ErrorCode::InvalidArgument,
                     std::string("--") + opt + " needs a number, got '" + *v + "'");
      slot = static_cast<float>(*d);
    }
    return {};
  };
  SIGNTS_RETURN_IF_ERROR(number("threshold", c.stddev_threshold));
  SIGNTS_RETURN_IF_ERROR(number("zero-interval", c.zero_interval));
  SIGNTS_RETURN_IF_ERROR(number("one-interval", c.one_interval));
  SIGNTS_RETURN_IF_ERROR(number("max-error-mm", c.max_error_mm));
  SIGNTS_RETURN_IF_ERROR(number("kbps", c.target_kbps));
  if (auto v = args.get("key-interval")) {
    auto k = parse_int(*v);
    if (!k || *k < 1 || *k > 255)
      return Error(ErrorCode::InvalidArgument, "--key-interval needs a frame count 1..255, got '" + *v + "'");
    c.key_interval = static_cast<int>(*k);
  }
  if (auto v = args.get("v4-revision")) {
    auto k = parse_int(*v);
    if (!k || *k < codec::kV4OldestRevision || *k > codec::kV4Revision)
      return Error(ErrorCode::InvalidArgument, "--v4-revision needs 3 or 4, got '" + *v + "'");
    c.v4_revision = static_cast<int>(*k);
  }
  const bool v4_only =
      args.get("max-error-mm") || args.get("kbps") || args.get("key-interval") || args.get("v4-revision");
  if (v4_only && c.codec != codec::CodecId::V4)
    return Error(ErrorCode::InvalidArgument,
                 "--max-error-mm, --kbps, --key-interval and --v4-revision apply to v4 only");
  if (args.get("kbps") && !(c.target_kbps > 0))
    return Error(ErrorCode::InvalidArgument, "--kbps needs a rate above 0");
  // --kbps searches the tolerance: a --max-error-mm beside it was ignored.
  if (args.get("kbps") && args.get("max-error-mm"))
    return Error(
        ErrorCode::InvalidArgument,
        "give --max-error-mm (the tolerance) or --kbps (a rate: the tolerance is searched), not both");
  const bool v2_only =
      args.get("threshold") || args.get("zero-interval") || args.get("one-interval") || args.get("tables");
  if (v2_only && c.codec != codec::CodecId::V2 && c.codec != codec::CodecId::V3)
    return Error(ErrorCode::InvalidArgument,
                 "--threshold, --zero-interval, --one-interval and --tables apply to v2 and v3 only");
  if (auto v = c.validate(); !v) {  // say which option the value came from
    std::string what = v.error().detail;
    for (const auto& [prefix, opt] : {std::pair<const char*, const char*>{"threshold", "--threshold"},
                                      {"max error", "--max-error-mm"},
                                      {"zero interval", "--zero-interval"},
                                      {"one interval", "--one-interval"},
                                      {"rate target", "--kbps"}})
      if (what.rfind(prefix, 0) == 0) what = std::string(opt) + ": " + what;
    return Error(v.error().code, what);
  }
  if (auto path = args.get("tables")) {
    auto tables = codec::read_tables_file(*path);
    if (!tables) return tables.error().in_file(*path);
    c.tables = std::move(tables).value();
    c.tables_trained = true;
  }
  return c;
}

namespace {
// load_clip_bytes(), and how many access units a stream cut mid-way had before
// its first header (`*skipped`, when given).
core::Result<codec::Clip> load_from_bytes(core::ByteSpan bytes, const std::string& path,
                                          std::size_t* skipped) {
  const std::string_view head(reinterpret_cast<const char*>(bytes.data()),
                              std::min<std::size_t>(bytes.size(), 16));
  if (codec::looks_like_baf(head)) {
    auto clip = codec::parse_baf(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    if (!clip) return clip.error().in_file(path);
    return clip;
  }
  if (codec::looks_like_stream(bytes)) {
    auto decoded = codec::decode_stream(bytes);
    if (!decoded) return decoded.error().in_file(path);
    if (skipped != nullptr) *skipped = decoded->skipped_before_header;
    return codec::clip_from_stream(*decoded);
  }
  // more motion inputs are recognised below by their owners
  // import_file() detects the other formats by content; a file of none of them
  // gets "not a BAF, .pose, BVH or JSON file" (docs/format/import.md §1).
  if (path != "-") return import::import_file(path);
  SIGNTS_ASSIGN_OR_RETURN(const StdinSpool spool, StdinSpool::from_bytes(bytes));
  auto clip = import::import_file(spool.path());
  if (!clip) return spool.named(clip.error());
  return clip;
}

core::Result<codec::Clip> load_from_path(const std::string& path, std::size_t* skipped) {
  // A directory of OpenPose frames, as import takes it (import.md §1).
  if (std::error_code ec; std::filesystem::is_directory(path, ec)) return import::import_file(path);
  auto bytes = core::read_file(path);
  if (!bytes) return bytes.error();
  return load_from_bytes(*bytes, path, skipped);
}
}  // namespace

core::Result<codec::Clip> load_clip(const std::string& path) { return load_from_path(path, nullptr); }

// The bytes go to a file named "-" in a private directory, so that what the
// importers say names "-" (their warnings and meta "source" use the file's
// base name), and a SIGINT, SIGTERM or SIGHUP removes both (core::remove_on_signal).
core::Result<StdinSpool> StdinSpool::from_bytes(core::ByteSpan bytes) {
  std::error_code ec;
  std::string dir = std::filesystem::temp_directory_path(ec).string();
  if (ec || dir.empty()) dir = "/tmp";
  std::string tmpl = dir + "/signts-stdin-XXXXXX";
  if (::mkdtemp(tmpl.data()) == nullptr)
    return core::Error(core::ErrorCode::Io,
                       std::string("cannot spool standard input: ") + std::strerror(errno));
  StdinSpool spool(tmpl, tmpl + "/-");
  const int fd = ::open(spool.path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0)
    return core::Error(core::ErrorCode::Io,
                       std::string("cannot spool standard input: ") + std::strerror(errno));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) {
      ::close(fd);
      return core::Error(core::ErrorCode::Io, "cannot spool standard input to " + tmpl);
    }
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return spool;
}

StdinSpool::StdinSpool(std::string dir, std::string path) : dir_(std::move(dir)), path_(std::move(path)) {
  // The file first: the handler unlinks in slot order, and rmdir needs it gone.
  core::remove_on_signal(path_);
  core::remove_on_signal(dir_, true);
}

StdinSpool::~StdinSpool() {
  if (dir_.empty()) return;
  ::unlink(path_.c_str());
  ::rmdir(dir_.c_str());
  core::forget_on_signal(path_);
  core::forget_on_signal(dir_);
}

core::Error StdinSpool::named(core::Error e) const {
  if (e.file == path_) e.file = "-";
  return e;
}

core::Result<codec::Clip> load_clip_bytes(core::ByteSpan bytes, const std::string& name) {
  return load_from_bytes(bytes, name, nullptr);
}

core::Result<codec::Clip> load_clip(const std::string& path, const std::string& command, bool quiet) {
  std::size_t skipped = 0;
  auto clip = load_from_path(path, &skipped);
  if (!clip || quiet) return clip;
  if (skipped > 0)
    warn(command, path + ": the stream begins mid-way: " + std::to_string(skipped) +
                      " access units before its first stream header are skipped (no decoder can read them)");
  for (const auto& [key, what] : {std::pair{"upright", "the picture turned "},
                                  {"up_axis", "the source's up axis "},
                                  {"aspect", "keypoints normalised to the picture; its aspect taken as "}})
    if (const std::string v = clip->meta_value(key); !v.empty()) warn(command, path + ": " + what + v);
  return clip;
}

bool names_pose_file(const std::string& path) {  // ".pose", in any case (".POSE")
  if (path.size() <= 5) return false;
  std::string ext = path.substr(path.size() - 5);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".pose";
}

std::optional<codec::FrameRate> parse_frame_rate(const std::string& text) {
  if (const auto slash = text.find('/'); slash != std::string::npos) {
    const auto n = parse_int(text.substr(0, slash)), d = parse_int(text.substr(slash + 1));
    if (!n || !d || *n <= 0 || *d <= 0 || *n > 1000000 || *d > 1000000 ||
        static_cast<double>(*n) / static_cast<double>(*d) > 1000 ||
        static_cast<double>(*n) / static_cast<double>(*d) < kMinFrameRate)
      return std::nullopt;
    return codec::FrameRate{static_cast<std::uint32_t>(*n), static_cast<std::uint32_t>(*d)};
  }
  const auto v = parse_double(text);
  if (!v || !(*v >= kMinFrameRate) || *v > 1000) return std::nullopt;
  return import::rate_from_fps(*v);
}

std::size_t header_interval(const codec::FrameRate& rate) {
  return static_cast<std::size_t>(std::max(1.0, std::ceil(rate.fps())));
}

std::size_t header_interval(const codec::StreamHeader& header) {
  return codec::header_interval_frames(header);
}

}  // namespace signts::tools
