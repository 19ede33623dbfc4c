// SPDX-License-Identifier: MIT
// H.264 video through libavcodec/libavformat, written through a custom
// AVIOContext into a core::AtomicFile, so a failed run leaves no file.
//
// READ ME FIRST (timing): the encoder time base is 1 / rate (e.g. 1/25 s, or
// 1001/30000 s), frame pts = round((pts_s - first pts_s) * rate), forced
// strictly increasing. Muxers may pick a finer stream time base; packets are
// rescaled. Output is deterministic: one encoder thread, bitexact flags.
#include "video_sink.hpp"

#include <cmath>
#include <cstdio>
#include <optional>
#include <string_view>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include "signts/core/file.hpp"

namespace signts::render {
namespace {
// -f takes FFmpeg's muxer names (matroska, mpegts, ...) and the file
// extensions users type for them, as -o does (x.mkv, x.ts).
std::string muxer_name(const std::string& format) {
  if (format == "mkv") return "matroska";
  if (format == "ts" || format == "m2t") return "mpegts";
  return format;
}

using core::Error;
using core::ErrorCode;

Error av_error(const std::string& what, int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof buf);
  return Error(ErrorCode::Io, what + ": " + buf);
}

const AVCodec* find_h264() {
  const AVCodec* c = avcodec_find_encoder_by_name("libx264");
  return c != nullptr ? c : avcodec_find_encoder(AV_CODEC_ID_H264);
}

#if LIBAVFORMAT_VERSION_MAJOR >= 61
int write_cb(void* opaque, const std::uint8_t* buf, int size) {
#else
int write_cb(void* opaque, std::uint8_t* buf, int size) {
#endif
  auto* file = static_cast<core::AtomicFile*>(opaque);
  return file->write(buf, static_cast<std::size_t>(size)) ? size : AVERROR(EIO);
}

std::int64_t seek_cb(void* opaque, std::int64_t offset, int whence) {
  std::FILE* f = static_cast<core::AtomicFile*>(opaque)->handle();
  if ((whence & AVSEEK_SIZE) != 0) {
    const off_t here = ftello(f);
    if (fseeko(f, 0, SEEK_END) != 0) return AVERROR(EIO);
    const off_t size = ftello(f);
    return fseeko(f, here, SEEK_SET) == 0 ? size : AVERROR(EIO);
  }
  if (fseeko(f, offset, whence & ~AVSEEK_FORCE) != 0) return AVERROR(EIO);
  return ftello(f);
}

class VideoSink final : public FrameSink {
 public:
  VideoSink(std::string path, const SinkOptions& o) : path_(std::move(path)), options_(o) {}
  ~VideoSink() override;
  core::Result<void> write(const Image& image, double pts_s) override;
  core::Result<void> finish() override;
  std::uint64_t frames_written() const override { return frames_; }
  std::uint64_t retimed_frames() const override { return retimed_; }
  std::uint64_t frame_periods() const override {
    return frames_ == 0 ? 0 : static_cast<std::uint64_t>(std::max<std::int64_t>(0, last_tick_) + 1);
  }

 private:
  core::Result<void> open(int width, int height);
  core::Result<void> open_encoder(int width, int height);
  core::Result<void> open_output();
  core::Result<void> drain();
  std::string path_;
  SinkOptions options_;
  std::optional<core::AtomicFile> file_;
  AVFormatContext* fmt_ = nullptr;
  AVCodecContext* enc_ = nullptr;
  AVStream* stream_ = nullptr;
  AVIOContext* io_ = nullptr;
  AVFrame* frame_ = nullptr;
  AVPacket* packet_ = nullptr;
  SwsContext* sws_ = nullptr;
  double origin_s_ = 0;
  std::int64_t last_tick_ = 0;
  std::uint64_t frames_ = 0, retimed_ = 0;
  bool finished_ = false;
};

VideoSink::~VideoSink() {
  sws_freeContext(sws_);
  av_frame_free(&frame_);
  av_packet_free(&packet_);
  avcodec_free_context(&enc_);
  avformat_free_context(fmt_);  // does not touch a custom pb
  if (io_ != nullptr) {
    av_freep(&io_->buffer);
    avio_context_free(&io_);
  }
}

core::Result<void> VideoSink::open_encoder(int width, int height) {
  const AVCodec* codec = find_h264();
  if (codec == nullptr) return Error(ErrorCode::Unsupported, "no H.264 encoder in this libavcodec");
  enc_ = avcodec_alloc_context3(codec);
  if (enc_ == nullptr) return Error(ErrorCode::Io, "cannot allocate the encoder");
  enc_->width = width;
  enc_->height = height;
  enc_->pix_fmt = AV_PIX_FMT_YUV420P;
  enc_->time_base = AVRational{static_cast<int>(options_.rate.den), static_cast<int>(options_.rate.num)};
  enc_->framerate = AVRational{static_cast<int>(options_.rate.num), static_cast<int>(options_.rate.den)};
  enc_->gop_size = static_cast<int>(std::lround(2 * options_.rate.fps()));
  enc_->thread_count = 1;  // deterministic output on any machine
  enc_->flags |= AV_CODEC_FLAG_BITEXACT;
  enc_->colorspace = AVCOL_SPC_SMPTE170M;  // swscale's default RGB -> YUV matrix is BT.601
  enc_->color_primaries = AVCOL_PRI_SMPTE170M;
  enc_->color_trc = AVCOL_TRC_SMPTE170M;
  enc_->color_range = AVCOL_RANGE_MPEG;
  if ((fmt_->oformat->flags & AVFMT_GLOBALHEADER) != 0) enc_->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  av_opt_set(enc_->priv_data, "preset", "veryfast", 0);
  av_opt_set(enc_->priv_data, "crf", std::to_string(options_.crf).c_str(), 0);
  // x264's macroblock-tree rate control reads memory it has not written
  // (seen with x264 r3095: one encode in seven of the same frames in one
  // process gave other bytes for the same pictures); off, the same frames
  // always give the same file.
  av_opt_set_int(enc_->priv_data, "mbtree", 0, 0);
  if (int r = avcodec_open2(enc_, codec, nullptr); r < 0) return av_error("cannot open the H.264 encoder", r);
  return {};
}

core::Result<void> VideoSink::open_output() {
  stream_ = avformat_new_stream(fmt_, nullptr);
  if (stream_ == nullptr) return Error(ErrorCode::Io, "cannot add a video stream");
  if (int r = avcodec_parameters_from_context(stream_->codecpar, enc_); r < 0)
    return av_error("codec parameters", r);
  stream_->time_base = enc_->time_base;
  stream_->avg_frame_rate = enc_->framerate;
  stream_->r_frame_rate = enc_->framerate;
  SIGNTS_ASSIGN_OR_RETURN(auto file, core::AtomicFile::create(path_));
  file_.emplace(std::move(file));
  constexpr int kIoBuffer = 1 << 16;
  auto* buf = static_cast<std::uint8_t*>(av_malloc(kIoBuffer));
  // A pipe cannot seek: the container then writes as it goes (matroska, mpegts).
  const bool seekable = fseeko(file_->handle(), 0, SEEK_CUR) == 0;
  io_ = avio_alloc_context(buf, kIoBuffer, 1, &*file_, nullptr, write_cb, seekable ? seek_cb : nullptr);
  if (io_ == nullptr) {
    av_free(buf);
    return Error(ErrorCode::Io, "cannot allocate the output context");
  }
  fmt_->pb = io_;
  fmt_->flags |= AVFMT_FLAG_CUSTOM_IO | AVFMT_FLAG_BITEXACT;
  if (int r = avformat_write_header(fmt_, nullptr); r < 0) {
    if (!seekable)  // mp4 and mov write their index at the start once the end is known
      return Error(ErrorCode::Io, std::string(fmt_->oformat->name) +
                                      " cannot be written to a pipe (it is not streamable): use -f matroska "
                                      "or mpegts")
          .in_file(path_);
    return av_error("cannot write the header", r).in_file(path_);
  }
  return {};
}

core::Result<void> VideoSink::open(int width, int height) {
  if (width % 2 != 0 || height % 2 != 0)
    return Error(ErrorCode::InvalidArgument, "H.264 yuv420p needs an even width and height");
  const std::string muxer = muxer_name(options_.format);
  const char* format = muxer.empty() ? nullptr : muxer.c_str();
  if (avformat_alloc_output_context2(&fmt_, nullptr, format, format ? nullptr : path_.c_str()) < 0 ||
      fmt_ == nullptr)
    return Error(ErrorCode::InvalidArgument, "cannot tell the video container from the file name");
  SIGNTS_RETURN_IF_ERROR(open_encoder(width, height));
  SIGNTS_RETURN_IF_ERROR(open_output());
  frame_ = av_frame_alloc();
  packet_ = av_packet_alloc();
  if (frame_ == nullptr || packet_ == nullptr) return Error(ErrorCode::Io, "cannot allocate frames");
  frame_->format = AV_PIX_FMT_YUV420P;
  frame_->width = width;
  frame_->height = height;
  if (int r = av_frame_get_buffer(frame_, 0); r < 0) return av_error("cannot allocate a frame", r);
  sws_ = sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P,
                        SWS_BICUBIC | SWS_ACCURATE_RND | SWS_BITEXACT, nullptr, nullptr, nullptr);
  if (sws_ == nullptr) return Error(ErrorCode::Io, "cannot set up colour conversion");
  return {};
}

core::Result<void> VideoSink::drain() {
  for (;;) {
    const int r = avcodec_receive_packet(enc_, packet_);
    if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return {};
    if (r < 0) return av_error("encoding failed", r);
    av_packet_rescale_ts(packet_, enc_->time_base, stream_->time_base);
    packet_->stream_index = stream_->index;
    if (int w = av_interleaved_write_frame(fmt_, packet_); w < 0)
      return av_error("write failed", w).in_file(path_);
  }
}

core::Result<void> VideoSink::write(const Image& image, double pts_s) {
  if (finished_) return Error(ErrorCode::InvalidArgument, "write after finish");
  if (!std::isfinite(pts_s)) return Error(ErrorCode::InvalidArgument, "frame time is not finite");
  if (enc_ == nullptr) {
    SIGNTS_RETURN_IF_ERROR(open(image.width, image.height));
    origin_s_ = pts_s;
  }
  if (image.width != enc_->width || image.height != enc_->height)
    return Error(ErrorCode::InvalidArgument, "every frame must have the same size");
  std::int64_t tick = std::llround((pts_s - origin_s_) * options_.rate.fps());
  if (frames_ > 0 && tick <= last_tick_) {
    tick = last_tick_ + 1;
    ++retimed_;
  }
  if (int r = av_frame_make_writable(frame_); r < 0) return av_error("frame buffer", r);
  const std::uint8_t* src[1] = {image.rgb.data()};
  const int stride[1] = {3 * image.width};
  sws_scale(sws_, src, stride, 0, image.height, frame_->data, frame_->linesize);
  frame_->pts = tick;
  if (int r = avcodec_send_frame(enc_, frame_); r < 0) return av_error("encoding failed", r);
  last_tick_ = tick;
  ++frames_;
  return drain();
}

core::Result<void> VideoSink::finish() {
  if (finished_) return {};
  if (enc_ == nullptr) return Error(ErrorCode::InvalidArgument, "no frames were written");
  finished_ = true;
  if (int r = avcodec_send_frame(enc_, nullptr); r < 0) return av_error("encoding failed", r);
  SIGNTS_RETURN_IF_ERROR(drain());
  if (int r = av_write_trailer(fmt_); r < 0) return av_error("cannot finish the file", r).in_file(path_);
  avio_flush(io_);
  if (io_->error < 0) return av_error("write failed", io_->error).in_file(path_);
  return file_->commit();
}

}  // namespace

core::Result<void> check_video_path(const std::string& path, const std::string& given) {
  const std::string format = muxer_name(given);
  const AVOutputFormat* of = av_guess_format(format.empty() ? nullptr : format.c_str(),
                                             format.empty() ? path.c_str() : nullptr, nullptr);
  if (of == nullptr && !format.empty())
    return Error(
        ErrorCode::InvalidArgument,
        "unknown format '" + given +
            "' (png, mp4, matroska or mkv, mov, mpegts or ts, or another FFmpeg muxer that holds H.264)");
  if (of == nullptr)
    return Error(
        ErrorCode::InvalidArgument,
        "unknown output type (use .mp4, .mkv, .mov, .ts, .avi or a %05d.png pattern, or give --format)");
  // 1 yes, 0 no, < 0 "cannot tell" (a muxer without a codec list): mpegts is
  // such a muxer and takes H.264 (stream_type 0x1B); gif, for one, does not.
  const int holds = avformat_query_codec(of, AV_CODEC_ID_H264, FF_COMPLIANCE_NORMAL);
  if (holds != 1 && !(holds < 0 && std::string_view(of->name) == "mpegts"))
    return Error(ErrorCode::InvalidArgument, std::string("container '") + of->name + "' cannot hold H.264");
  if (find_h264() == nullptr) return Error(ErrorCode::Unsupported, "no H.264 encoder in this libavcodec");
  return {};
}

std::unique_ptr<FrameSink> make_video_sink(const std::string& path, const SinkOptions& options) {
  av_log_set_level(AV_LOG_QUIET);  // libraries do not print; errors are returned
  return std::make_unique<VideoSink>(path, options);
}

}  // namespace signts::render
