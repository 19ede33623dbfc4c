// SPDX-License-Identifier: MIT
#pragma once
#include <memory>
#include <string>

#include "signts/render/frame_sink.hpp"

namespace signts::render {

/// Checks that `path` names a container libavformat can write H.264 into and
/// that an H.264 encoder exists (InvalidArgument, Unsupported).
core::Result<void> check_video_path(const std::string& path, const std::string& format = {});
/// An H.264 (yuv420p) video sink; the encoder opens on the first frame,
/// when the size is known. FFmpeg's own logging is silenced (errors come
/// back as Results).
std::unique_ptr<FrameSink> make_video_sink(const std::string& path, const SinkOptions& options);

}  // namespace signts::render
