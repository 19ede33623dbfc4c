// SPDX-License-Identifier: MIT
#pragma once
// Body Animation Files (docs/format/baf.md): a text header, then per frame a
// "frame" line and one line of 13 numbers per bone. Floats are written in
// their shortest round-trip form, so write -> read gives identical floats.
#include <cstdio>
#include <string>
#include <string_view>

#include "signts/codec/clip.hpp"
#include "signts/core/result.hpp"

namespace signts::codec {

/// Parses BAF text. Errors carry line and column (Location::at_line) and say
/// what was expected; `file` is left for the caller (Error::in_file).
core::Result<Clip> parse_baf(std::string_view text);
/// Reads and parses a BAF file; errors name the file.
core::Result<Clip> read_baf(const std::string& path);
/// True if `head` (the first bytes of a file) looks like BAF.
bool looks_like_baf(std::string_view head);

/// The header (everything up to and including "end_header").
std::string baf_header(const Clip& clip_header);
/// One frame block.
std::string baf_frame(std::size_t index, const Frame& frame);
/// The whole file.
std::string format_baf(const Clip& clip);
/// Writes a BAF file atomically (temp name, rename on success).
core::Result<void> write_baf(const std::string& path, const Clip& clip);

}  // namespace signts::codec
